"""Type stubs of orchard_hand. Units SI (m, rad, N, N m, Pa, kg, s); poses and Jacobians in the
hand frame H of the model (origin at the middle finger's base joint, x along the fingers, palm
facing -y_H). Result dicts carry the field names of the CLI's ``--json`` output."""

import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

PathLike = Union[str, os.PathLike[str]]

class OrchardError(Exception):
    """Base class of the errors of orchard_hand."""

class InputError(ValueError):
    """Bad input (unreadable or invalid file, unknown name, value out of range); the message
    names the file or field, as the CLI's does."""

class Model:
    """A hand model (immutable)."""
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int:
        """Number of joint coordinates (rad for revolute, m for prismatic joints)."""
    @property
    def joint_names(self) -> List[str]:
        """Names of the entries of q, in order."""
    @property
    def link_names(self) -> List[str]:
        """Link names in model order (the keys of fk)."""
    @property
    def actuator_names(self) -> List[str]: ...
    def fk(self, q: Sequence[float]) -> Dict[str, np.ndarray]:
        """Link name -> pose of the link frame in H, a (4, 4) homogeneous matrix (m)."""
    def fk_batch(self, qs: np.ndarray) -> Dict[str, np.ndarray]:
        """fk of every row of qs (N, nq): link name -> (N, 4, 4)."""
    def jacobian(
        self, q: Sequence[float], link: str, point_link: Sequence[float] = ...
    ) -> np.ndarray:
        """(6, nq): rows 0-2 the velocity (m/s) of the point point_link (m, link frame) of
        link, rows 3-5 the link's angular velocity (rad/s), both in H, per unit joint speed."""
    def ik(
        self,
        targets: Union[Mapping[str, Sequence[float]], Sequence[Tuple[str, Sequence[float]]]],
        seed: Union[None, Sequence[float], Mapping[str, float]] = None,
        tolerance_m: Optional[float] = None,
        starts: Optional[int] = None,
    ) -> Dict[str, Any]:
        """Fingertip IK: finger (name or role) -> target in H (m); seed in actuator space.
        ``orchard-hand ik --json`` plus ``q`` (joint positions, joint_names order) and ``u``
        (actuator positions); ``tasks[i]["target"/"reached"]`` numpy (3,) in H, m. Not
        converging is ``status == {"unreachable": {"residual": m}}``, not an exception."""

def builtin_hand() -> Model:
    """The built-in 14-DOF orchard hand."""

def load_model(path: PathLike) -> Model:
    """A hand model from a .toml or .urdf file (InputError on bad files)."""

def analyze_grasp(grasp: Union[Dict[str, Any], PathLike]) -> Dict[str, Any]:
    """The grasp analysis of a grasp in the grasp JSON format (dict or path), as
    ``orchard-hand grasp analyze FILE --json`` prints it (SI; contacts in the object frame O)."""

def kapandji(model: Optional[Model] = None, tolerance_m: Optional[float] = None) -> Dict[str, Any]:
    """The Kapandji test (``orchard-hand kapandji --json``)."""

def workspace_volumes(
    model: Optional[Model] = None, samples_per_finger: int = 100_000, resolution_m: float = 0.002
) -> Dict[str, Any]:
    """Fingertip workspace volumes (the ``volumes`` of ``orchard-hand workspace --json``)."""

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
    """One Hertz contact, pad (body 1) on fruit (body 2), force N, radii m, moduli and
    pressures Pa (``orchard-hand hertz --json``)."""

def experiments(
    quick: bool = False,
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    out_dir: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """The paper's experiments on the built-in hand (``orchard-hand experiments --json``;
    keys kapandji, workspace, table2, table3, range, control, ...)."""

def objects(path: Optional[PathLike] = None) -> List[Dict[str, Any]]:
    """Object summaries (``orchard-hand objects --json``)."""

def gestures(path: Optional[PathLike] = None) -> List[Dict[str, Any]]:
    """The gestures (``orchard-hand gestures --json``)."""

def plan_gesture(
    gesture: str,
    object: str,
    model: Optional[Model] = None,
    objects: Optional[PathLike] = None,
    gestures: Optional[PathLike] = None,
    seed: int = 0,
) -> Dict[str, Any]:
    """Grasp synthesis: the plan with its status (positions in H, m; forces N; pressures Pa)."""

def batch_rows(
    objects: Optional[PathLike] = None,
    gestures: Union[str, Iterable[str]] = "all",
    poses: int = 1,
    seed: int = 0,
    shard: str = "0/1",
    model: Optional[Model] = None,
) -> List[Dict[str, Any]]:
    """Rows of the batch grid object x gesture x pose (offsets in m and rad, H; forces N;
    peak_pressure Pa; elapsed_s s), in cell order."""

def batch(
    out: PathLike,
    objects: Optional[PathLike] = None,
    gestures: Union[str, Iterable[str]] = "all",
    poses: int = 1,
    seed: int = 0,
    shard: str = "0/1",
    model: Optional[Model] = None,
) -> Dict[str, Any]:
    """The batch into out (.csv, .jsonl or .parquet), resumable; the summary."""

def read_batch(path: PathLike) -> List[Dict[str, Any]]:
    """Rows of a batch output file."""
