"""orchard_hand: grasp analysis for dexterous hands (Python bindings of the orchard-hand toolkit).

Every result carries the field names and values of the command line's ``--json`` output (the
library's own serde output, parsed with :mod:`json`). Units SI (m, rad, N, N m, Pa, kg, s);
link poses and Jacobians in the hand frame H of the model. Bad input raises :class:`InputError`
(a :class:`ValueError`) with the library's located message.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import InputError, OrchardError

__all__ = [
    "InputError",
    "OrchardError",
    "Model",
    "builtin_hand",
    "load_model",
    "analyze_grasp",
    "kapandji",
    "workspace_volumes",
    "objects",
    "gestures",
    "plan_gesture",
    "batch",
    "batch_rows",
    "read_batch",
]

PathLike = Union[str, "os.PathLike[str]"]


def _path(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)


class Model:
    """A hand model (immutable). Joint positions q in rad (revolute) or m (prismatic)."""

    def __init__(self, native: "_native.Model"):
        self._native = native

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def nq(self) -> int:
        """Number of joint coordinates."""
        return self._native.nq

    @property
    def joint_names(self) -> List[str]:
        return list(self._native.joint_names)

    @property
    def link_names(self) -> List[str]:
        return list(self._native.link_names)

    @property
    def actuator_names(self) -> List[str]:
        return list(self._native.actuator_names)

    def fk(self, q: Sequence[float]) -> Dict[str, np.ndarray]:
        """Pose (4 x 4 homogeneous, translation in m) of every link frame in H, by link name."""
        q = np.asarray(q, dtype=float).ravel()
        return {
            name: np.asarray(m, dtype=float).reshape(4, 4)
            for name, m in self._native.fk(q.tolist())
        }

    def fk_batch(self, qs: np.ndarray) -> Dict[str, np.ndarray]:
        """fk of each row of ``qs`` (shape (N, nq)): link name -> array (N, 4, 4)."""
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        poses = [self.fk(q) for q in qs]
        return {name: np.stack([p[name] for p in poses]) for name in self.link_names}

    def jacobian(
        self, q: Sequence[float], link: str, point_link: Sequence[float] = (0.0, 0.0, 0.0)
    ) -> np.ndarray:
        """The 6 x nq Jacobian of the point ``point_link`` (m, in the link's frame) of ``link``:
        rows are the point's linear velocity (m/s) then the link's angular velocity (rad/s),
        both in H, per unit joint velocity."""
        q = np.asarray(q, dtype=float).ravel()
        p = tuple(float(x) for x in point_link)
        if len(p) != 3:
            raise InputError("point_link: expected 3 coordinates")
        flat = self._native.jacobian(q.tolist(), link, p)
        return np.asarray(flat, dtype=float).reshape(6, self.nq)

    def __repr__(self) -> str:
        return repr(self._native)


def builtin_hand() -> Model:
    """The built-in 14-DOF orchard hand."""
    return Model(_native.builtin_hand())


def load_model(path: PathLike) -> Model:
    """A hand model from a ``.toml`` (the model file format) or ``.urdf`` file."""
    return Model(_native.load_model(os.fspath(path)))


def analyze_grasp(grasp: Union[Dict[str, Any], PathLike]) -> Dict[str, Any]:
    """The grasp analysis (``orchard_grasp::analysis::analyze_grasp``, default options) of a
    grasp in the grasp JSON format, given as a dict or as a file path. The same dict as
    ``orchard-hand grasp analyze FILE --json``."""
    if isinstance(grasp, dict):
        out = _native.analyze_grasp_json(text=json.dumps(grasp))
    else:
        out = _native.analyze_grasp_json(path=os.fspath(grasp))
    return json.loads(out)


def kapandji(model: Optional[Model] = None, tolerance_m: Optional[float] = None) -> Dict[str, Any]:
    """The Kapandji opposition test of the thumb (``orchard_kinematics::kapandji``): score and
    per-level results, the same dict as ``orchard-hand kapandji --json`` (``tolerance_m``: the
    touch distance, m; default the library's)."""
    native = None if model is None else model._native
    return json.loads(_native.kapandji_json(native, tolerance_m))


def workspace_volumes(
    model: Optional[Model] = None, samples_per_finger: int = 100_000, resolution_m: float = 0.002
) -> Dict[str, Any]:
    """Fingertip workspace volumes (``orchard_kinematics::workspace``): Halton samples per finger,
    voxel volumes at ``resolution_m`` (m, m³ in the result), the same dict as the ``volumes`` of
    ``orchard-hand workspace --samples N --resolution-mm R --json``."""
    native = None if model is None else model._native
    return json.loads(_native.workspace_volumes_json(native, samples_per_finger, resolution_m))


def objects(path: Optional[PathLike] = None) -> List[Dict[str, Any]]:
    """Summaries of the objects of an object file (default: the built-in library)."""
    return json.loads(_native.objects_json(_path(path)))


def gestures(path: Optional[PathLike] = None) -> List[Dict[str, Any]]:
    """The gestures of a gesture file (default: the built-in library of 13)."""
    return json.loads(_native.gestures_json(_path(path)))


def plan_gesture(
    gesture: str,
    object: str,
    model: Optional[Model] = None,
    objects: Optional[PathLike] = None,
    gestures: Optional[PathLike] = None,
    seed: int = 0,
) -> Dict[str, Any]:
    """Grasp synthesis of a named gesture on a named object (``plan_gesture``, default
    planner settings): the plan with its ``status`` (``stable``, ``unreachable``, ...)."""
    return json.loads(
        _native.plan_gesture_json(
            gesture,
            object,
            model=None if model is None else model._native,
            objects=_path(objects),
            gestures=_path(gestures),
            seed=seed,
        )
    )


def _gesture_list(gestures: Union[str, Iterable[str]]) -> List[str]:
    if isinstance(gestures, str):
        return [g.strip() for g in gestures.split(",") if g.strip()]
    return list(gestures)


def batch_rows(
    objects: Optional[PathLike] = None,
    gestures: Union[str, Iterable[str]] = "all",
    poses: int = 1,
    seed: int = 0,
    shard: str = "0/1",
    model: Optional[Model] = None,
) -> List[Dict[str, Any]]:
    """The rows of a batch (object x gesture x pose, see ``orchard_planning::batch``) in grid
    order, evaluated in parallel in memory."""
    return json.loads(
        _native.batch_rows_json(
            objects=_path(objects),
            gestures=_gesture_list(gestures),
            poses=poses,
            seed=seed,
            shard=shard,
            model=None if model is None else model._native,
        )
    )


def batch(
    out: PathLike,
    objects: Optional[PathLike] = None,
    gestures: Union[str, Iterable[str]] = "all",
    poses: int = 1,
    seed: int = 0,
    shard: str = "0/1",
    model: Optional[Model] = None,
) -> Dict[str, Any]:
    """A batch into ``out`` (``.csv``, ``.jsonl`` or ``.parquet``), resumable: cells already in the file are
    skipped. Returns the summary (cells, skipped, evaluated, stable, elapsed_s, rate_per_s)."""
    return json.loads(
        _native.run_batch_json(
            os.fspath(out),
            objects=_path(objects),
            gestures=_gesture_list(gestures),
            poses=poses,
            seed=seed,
            shard=shard,
            model=None if model is None else model._native,
        )
    )


def read_batch(path: PathLike) -> List[Dict[str, Any]]:
    """The rows of a batch output file (CSV, JSON lines or Parquet), in file order."""
    return json.loads(_native.read_batch_json(os.fspath(path)))
