"""sklearn-crfsuite's utils."""
from .metrics import flatten  # noqa: F401
