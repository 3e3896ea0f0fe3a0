"""orchard_hand: grasp analysis for dexterous hands (Python bindings of the orchard-hand toolkit).

Every result carries the field names and values of the command line's ``--json`` output (the
library's own serde output, parsed with :mod:`json`). Units SI (m, rad, N, N m, Pa, kg, s);
link poses and Jacobians in the hand frame H of the model. Bad input raises :class:`InputError`
(a :class:`ValueError`) with the library's located message.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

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
    "hertz",
    "experiments",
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

    def ik(
        self,
        targets: Union[Mapping[str, Sequence[float]], Sequence[Tuple[str, Sequence[float]]]],
        seed: Union[None, Sequence[float], Mapping[str, float]] = None,
        tolerance_m: Optional[float] = None,
        starts: Optional[int] = None,
    ) -> Dict[str, Any]:
        """Fingertip inverse kinematics (``orchard_kinematics::fingertip_ik``): the tip of each
        finger (a finger name, or a role such as ``"thumb"``) to its target, a 3-vector in the
        hand frame H, m. ``targets``: a dict finger -> target or a list of (finger, target)
        pairs. Only the actuators of the targeted fingers move (bounded Levenberg-Marquardt over
        the actuators, so coupled joints stay coupled, with deterministic quasi-random restarts).

        ``seed``: starting actuator positions, an array in :attr:`actuator_names` order or a dict
        actuator name -> value (others 0); default all zero. ``tolerance_m``: converged when the
        stacked residual norm is at most this (m; default the library's, 1e-7 m). ``starts``:
        quasi-random starts after the seed (default the library's, 8; at most 1000).

        Returns the dict of ``orchard-hand ik --json``: ``status`` is ``"converged"`` or
        ``{"unreachable": {"residual": r}}`` (r in m) -- not converging is a normal result
        reported as this status, not an exception; ``residual`` (m), ``tasks`` (per target:
        ``finger``, ``target`` and ``reached`` as numpy arrays in H, m, ``residual`` m),
        ``joint_positions`` (joint name -> rad or m) and ``actuator_positions`` (actuator name ->
        position), ``iterations``, ``starts_used``; plus ``q``, the joint positions as a numpy
        array in :attr:`joint_names` order (the input of :meth:`fk`), and ``u``, the actuator
        positions as an array in :attr:`actuator_names` order."""
        pairs = list(targets.items()) if isinstance(targets, Mapping) else list(targets)
        fingers = [str(f) for f, _ in pairs]
        points = []
        for i, (_, t) in enumerate(pairs):
            t = np.asarray(t, dtype=float).ravel()
            if t.shape != (3,):
                raise InputError(f"targets[{i}]: expected 3 coordinates (m, in H), got {t.size}")
            points.append(tuple(float(x) for x in t))
        if isinstance(seed, Mapping):
            names = self.actuator_names
            u0 = np.zeros(len(names))
            for name, x in seed.items():
                if name not in names:
                    raise InputError(f"seed: unknown actuator '{name}' (model '{self.name}')")
                u0[names.index(name)] = float(x)
            seed = u0
        seed_list = None if seed is None else np.asarray(seed, dtype=float).ravel().tolist()
        r = json.loads(self._native.ik_json(fingers, points, seed_list, tolerance_m, starts))
        for task in r["tasks"]:
            task["target"] = np.asarray(task["target"], dtype=float)
            task["reached"] = np.asarray(task["reached"], dtype=float)
        r["q"] = np.array([r["joint_positions"][n] for n in self.joint_names], dtype=float)
        r["u"] = np.array([r["actuator_positions"][n] for n in self.actuator_names], dtype=float)
        return r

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


def hertz(
    force_n: float,
    r1_m: Optional[float] = None,
    r2_m: Optional[float] = None,
    material1: Optional[str] = None,
    material2: Optional[str] = None,
    e1_pa: Optional[float] = None,
    nu1: Optional[float] = None,
    e2_pa: Optional[float] = None,
    nu2: Optional[float] = None,
    mu: Optional[float] = None,
    allowable_pressure_pa: Optional[float] = None,
) -> Dict[str, Any]:
    """One Hertz contact (``orchard_planning::hertz::hertz_contact``, paper section 4.3 with
    eq. (15) corrected) between a fingertip pad (body 1) and a fruit (body 2) under the normal
    force ``force_n`` (N). Radii ``r1_m``, ``r2_m`` in m (``math.inf`` for a flat; default the
    built-in hand's index pad and half the navel orange of paper Table 3). Each body is a
    library material (``material1``: a name or unique prefix; default the library's pad /
    object material) or given constants (``e1_pa``: Young's modulus, Pa, with ``nu1``:
    Poisson's ratio). ``mu``: friction coefficient of the torsional limit (default the material
    pair's, else the library's default pair's); ``allowable_pressure_pa``: body 2's allowable
    peak pressure for the bruise check, Pa (default its material's).

    Returns the dict of ``orchard-hand hertz --json`` (SI): ``body1``, ``body2`` (material,
    radius_m, youngs_modulus_pa, poisson_ratio), ``patch`` (force_n, indentation_m,
    contact_radius_m, peak_pressure_pa, stiffnesses, ...), ``mu``, ``mu_source``,
    ``torsional_friction_limit_nm`` (N m) and ``bruise_check`` (``None`` when no allowable
    pressure is known)."""
    return json.loads(
        _native.hertz_json(
            force_n,
            r1_m=r1_m,
            r2_m=r2_m,
            material1=material1,
            material2=material2,
            e1_pa=e1_pa,
            nu1=nu1,
            e2_pa=e2_pa,
            nu2=nu2,
            mu=mu,
            allowable_pressure_pa=allowable_pressure_pa,
        )
    )


def experiments(
    quick: bool = False,
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    out_dir: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """Every experiment of the paper in simulation on the built-in hand
    (``orchard_experiments::run::run_experiments``): the Kapandji test, the fingertip
    workspaces, Table 2 (stability trials), Table 3 (the navel orange's contact forces), the
    graspable range and the joint-control responses. ``quick``: the reduced settings
    (``ExperimentOptions::quick``, a few seconds; the full run takes about 30 s of CPU);
    ``trials``: trials per Table 2 group (default 3, as in the paper); ``seed``: seed of the
    placement search and the sensor noise (default 0); ``out_dir``: also write report.md,
    report.html, results.json and the figures there (default: compute only).

    Returns the dict of ``orchard-hand experiments --json`` (SI): ``hand``, ``seed``,
    ``trials``, ``kapandji``, ``workspace``, ``table2``, ``table3``, ``range``, ``control``,
    ``files`` (written, relative to ``out_dir``), ``timings_s`` and ``elapsed_s`` (s). The
    same seed gives the same report, the timings aside."""
    return json.loads(
        _native.experiments_json(quick=quick, trials=trials, seed=seed, out_dir=_path(out_dir))
    )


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
