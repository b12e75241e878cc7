"""Errors of the feature commands (their messages are meant for the user's screen)."""


class FeatureError(ValueError):
    """Bad input for the feature commands; the message is meant for the user's screen."""


class DamagedRunError(FeatureError):
    """A run whose samples are not finite or cannot be read, inside a sound dataset."""
