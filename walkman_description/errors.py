"""The description's error: a bad variant name, foot size or side."""

from walkman_msgs_py.errors import WalkmanError


class DescriptionError(WalkmanError, ValueError):
    """An argument of the description API is not one of the accepted values.

    The message names what was received and what is accepted.
    """
