"""The root of walkman's exception tree (shared by every layer, imports nothing)."""


class WalkmanError(Exception):
    """Base class of every error walkman raises on purpose."""


class ContractError(WalkmanError):
    """A message or record broke the interface contract (shape, finiteness, range, names)."""
