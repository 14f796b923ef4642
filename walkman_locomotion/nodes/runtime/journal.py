"""Publication journals on the node side: a publisher whose messages also go to a journal file.

The orchestrator gives each of its own nodes a `journal` file and the comma-separated topics to
journal there (`journal_topics`); the recorder merges the files into run.mcap instead of
subscribing those topics (`walkman_locomotion.recording.journal`). A node started by hand has
neither ('' by default) and publishes as any ROS node.
"""

from __future__ import annotations

from typing import Any

from walkman_locomotion.recording.journal import JournalWriter
from walkman_msgs_py import topics
from walkman_msgs_py.errors import ContractError

JOURNAL, JOURNAL_TOPICS = "journal", "journal_topics"
"""ROS parameters: a journal file, and the comma-separated topics journaled there."""


def open_journal(node: Any) -> tuple[JournalWriter | None, frozenset[str]]:
    """Declare `node`'s journal parameters; (the journal writer, its topics) if both are set.

    Returns:
        (None, empty) when `journal` or `journal_topics` is ''.
    """
    for name in (JOURNAL, JOURNAL_TOPICS):
        if not node.has_parameter(name):
            node.declare_parameter(name, "")
    path = str(node.get_parameter(JOURNAL).value)
    wanted = frozenset(t for t in str(node.get_parameter(JOURNAL_TOPICS).value).split(",") if t)
    if not path or not wanted:
        return None, frozenset()
    return JournalWriter(path), wanted


class JournaledPublisher:
    """An rclpy publisher and, if its topic is journaled, the journal channel it also writes.

    `publish` sends over DDS first, then appends the bytes (as given, or the message
    serialized) to the journal.

    Attributes:
        publisher: the rclpy publisher.
        journaled: its messages go to the journal (the recorder does not subscribe the topic).
    """

    def __init__(self, publisher: Any, journal: JournalWriter | None, topic_names: frozenset[str]):
        """Wrap `publisher`; register its channel in `journal` if its topic is in `topic_names`.

        Raises:
            ContractError: a journaled topic not in the topic table, or without a header stamp.
        """
        channel = None
        if journal is not None and publisher.topic_name in topic_names:
            topic = topics.TOPICS.get(publisher.topic_name)
            if topic is None:
                raise ContractError(
                    f"journal topic {publisher.topic_name} is not in the topic table"
                )
            channel = journal.channel(topic.name, topic.type)
        self.publisher = publisher
        self.journaled = channel is not None
        self._journal, self._channel = journal, channel

    @property
    def topic_name(self) -> str:
        """The fully qualified topic name."""
        return str(self.publisher.topic_name)

    def get_subscription_count(self) -> int:
        """Matched DDS readers (a journal is not one)."""
        return int(self.publisher.get_subscription_count())

    def publish(self, msg: Any) -> None:
        """Publish `msg` (a message or its CDR bytes) over DDS, then journal it."""
        self.publisher.publish(msg)
        if self._journal is not None and self._channel is not None:
            if not isinstance(msg, bytes):
                from rclpy.serialization import serialize_message

                msg = serialize_message(msg)
            self._journal.write(self._channel, msg)
