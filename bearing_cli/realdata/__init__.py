"""Real recordings in, through the field's loader (bearing-datasets).

* ``recording``: ``Recording`` (one acquisition: label, operating point, channels in SI
  units) and ``write_dataset``, which stores recordings in the layout of a ``bearing``
  dataset, marked ``data_origin = real``;
* ``cwru``: the Case Western Reserve University ``.mat`` files, identified by content
  (the sha256 that bearing-datasets pins for each official file) and labelled from its
  CWRU tables;
* ``bdsets``: recordings of any dataset built by bearing-datasets (``bearing_datasets.open``).
"""

from .cwru import (
    CwruError,
    check_channel,
    identify_cwru,
    read_cwru,
    read_cwru_files,
    read_pins,
)
from .recording import REAL, Recording, write_dataset

__all__ = [
    "REAL",
    "CwruError",
    "Recording",
    "check_channel",
    "identify_cwru",
    "read_cwru",
    "read_cwru_files",
    "read_pins",
    "write_dataset",
]
