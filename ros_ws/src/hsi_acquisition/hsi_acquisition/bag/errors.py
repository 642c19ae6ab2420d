"""Errors of the bag tooling. Each message is one line a CLI can print as is."""


class BagError(Exception):
    """A bag cannot be read, written or repaired; the message names the file and the fix."""


class UnknownMessageType(BagError):
    """A message type has no definition on this machine."""
