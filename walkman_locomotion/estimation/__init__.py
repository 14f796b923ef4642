"""State estimation from the robot's own sensors (IMU, encoders, foot F/T): no ground truth."""

from walkman_locomotion.estimation.base_state import BaseState, BaseStateEstimator
from walkman_locomotion.estimation.config import EstimatorConfig
from walkman_locomotion.estimation.contact_state import ContactDetector

__all__ = ["BaseState", "BaseStateEstimator", "ContactDetector", "EstimatorConfig"]
