"""Identity of a run: canonical JSON, the run id and the derived seed (see ``sweep``).

* the run's seed is the first 63 bits of the SHA-256 of the canonical JSON of
  ``{"base_seed", "repeat", "scenario"}``, ``scenario`` being the fully resolved run
  without ``seed`` and ``name``;
* the run id is the first 16 hex digits of the SHA-256 of the canonical JSON of the fully
  resolved run, derived seed included.

``PointJson`` gives both for the repeats of one point with one serialisation.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any


def canonical_json(obj: Any) -> str:
    """Sorted keys, no spaces, shortest float repr: the same text in any process."""
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


def sha256_hex(obj: Any) -> str:
    return hashlib.sha256(canonical_json(obj).encode()).hexdigest()


def derive_seed(resolved: dict, repeat: int) -> int:
    """Seed of a run from the run itself (see the module docstring)."""
    scenario = {k: v for k, v in resolved.items() if k not in ("seed", "name")}
    digest = hashlib.sha256(
        canonical_json(
            {"base_seed": resolved.get("seed", 0), "repeat": repeat, "scenario": scenario}
        ).encode()
    ).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def run_id_of(resolved: dict) -> str:
    return sha256_hex(resolved)[:16]


class PointJson:
    """Canonical JSON of a resolved run, section by section, so that the seeds and ids of
    its repeats cost one serialisation: ``canonical_json`` of a dict is
    ``{"key":value,...}`` in sorted key order, so the pieces join to the same text."""

    def __init__(self, resolved: dict):
        self._parts = {k: canonical_json(v) for k, v in resolved.items() if k != "seed"}
        scenario = ",".join(
            f"{canonical_json(k)}:{v}" for k, v in sorted(self._parts.items()) if k != "name"
        )
        self._scenario = "{" + scenario + "}"
        self._base_seed = resolved.get("seed", 0)

    def seed(self, repeat: int) -> int:
        """``derive_seed(resolved, repeat)``."""
        text = (
            f'{{"base_seed":{canonical_json(self._base_seed)},"repeat":{repeat},'
            f'"scenario":{self._scenario}}}'
        )
        return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "big") >> 1

    def run_id(self, seed: int) -> str:
        """``run_id_of({**resolved, "seed": seed})``."""
        parts = {**self._parts, "seed": canonical_json(seed)}
        text = "{" + ",".join(f"{canonical_json(k)}:{v}" for k, v in sorted(parts.items())) + "}"
        return hashlib.sha256(text.encode()).hexdigest()[:16]
