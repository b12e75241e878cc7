"""Classifiers trained on simulated data, evaluated on real or simulated recordings.

* ``model``: ``train`` (a scikit-learn pipeline on a feature table, stored with its
  feature configuration, label set and training-data digest), ``save_model`` /
  ``load_model``, and the guard that refuses tables holding real recordings;
* ``windows``: recordings cut into windows, resampled to the model's rate with an
  anti-alias filter, and their features (the code of ``bearing features``);
* ``evaluate``: predictions per window, confusion matrix and accuracies.
"""

from .evaluate import Evaluation, evaluate_model
from .model import ModelError, TrainedModel, load_model, save_model, train

__all__ = [
    "Evaluation",
    "ModelError",
    "TrainedModel",
    "evaluate_model",
    "load_model",
    "save_model",
    "train",
]
