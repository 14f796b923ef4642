"""`WalkmanNode`: an rclpy node with the runtime's publishers and polled subscriptions.

`TypedNode` is rclpy's `Node` with the annotations its `get_logger` and `destroy_node` lack, so
the nodes built on it are type-checked where they log.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, cast

from rclpy.node import Node

from walkman_locomotion.nodes.runtime.journal import JournaledPublisher, open_journal
from walkman_locomotion.nodes.runtime.polling import untaken
from walkman_msgs_py import topics
from walkman_msgs_py.qos import make_publisher, reader_qos_for
from walkman_msgs_py.topics import message_class


class NodeLogger(Protocol):
    """The methods of rclpy's `RcutilsLogger` the nodes call (rclpy leaves them unannotated).

    Keyword arguments are rclpy's filters, e.g. `throttle_duration_sec` [s] or `once`.
    """

    def info(self, message: str, **kwargs: Any) -> bool:
        """Log `message` at INFO severity; False if a filter dropped it."""
        ...

    def warning(self, message: str, **kwargs: Any) -> bool:
        """Log `message` at WARN severity; False if a filter dropped it."""
        ...

    def error(self, message: str, **kwargs: Any) -> bool:
        """Log `message` at ERROR severity; False if a filter dropped it."""
        ...


class TypedNode(Node):
    """rclpy's `Node`, its unannotated `get_logger` and `destroy_node` given types (typed once)."""

    def get_logger(self) -> NodeLogger:
        """This node's logger (rclpy's `RcutilsLogger`)."""
        return cast("Callable[[], NodeLogger]", super().get_logger)()

    def destroy_node(self) -> None:
        """Destroy the node and every entity it created (rclpy's `Node.destroy_node`)."""
        cast("Callable[[], None]", super().destroy_node)()


class WalkmanNode(TypedNode):
    """A node of the graph: journaled publishers (`publisher`) and polled subscriptions.

    The journal parameters are declared and the journal opened first, so every publisher made by
    `publisher` knows whether it journals. Polled subscriptions belong to a helper node
    `<name>_polled` that no executor spins, made at the first one and destroyed with this node.

    Attributes:
        journaled_topics: the topics this node journals (the recorder does not subscribe them).
    """

    def __init__(self, node_name: str, **node_kwargs: Any) -> None:
        """Create the node `node_name` (rclpy keyword arguments) and open its journal if set."""
        super().__init__(node_name, **node_kwargs)
        journal, journaled_topics = open_journal(self)
        self.journaled_topics = journaled_topics
        self._journal = journal
        self._polled_node: Any = None

    def publisher(self, topic: topics.Topic) -> JournaledPublisher:
        """A publisher of the contract `topic` (writer QoS), journaled if its topic is."""
        return JournaledPublisher(make_publisher(self, topic), self._journal, self.journaled_topics)

    def polled_subscription(self, topic: topics.Topic) -> Any:
        """A raw subscription to `topic` (reader QoS) that no executor wakes for (`take_raw`).

        It belongs to the helper node, with this node's namespace and topic remaps (not the
        process's `__node` remap).
        """
        if self._polled_node is None:
            import rclpy

            self._polled_node = rclpy.create_node(
                f"{self.get_name()}_polled",
                namespace=self.get_namespace(),
                context=self.context,
                use_global_arguments=False,
                start_parameter_services=False,
            )
        name = self.resolve_topic_name(topic.name)
        return self._polled_node.create_subscription(
            message_class(topic.type), name, untaken, reader_qos_for(topic), raw=True
        )

    def destroy_node(self) -> None:
        """Destroy the helper node, then this node, then close the journal."""
        if self._polled_node is not None:
            self._polled_node.destroy_node()
        super().destroy_node()
        if self._journal is not None:
            self._journal.close()


def journaled_topics(node: Any) -> frozenset[str]:
    """The topics `node` journals (none for a plain rclpy node)."""
    return node.journaled_topics if isinstance(node, WalkmanNode) else frozenset()
