"""Writes the MJCF fixtures that MuJoCo itself makes from the Allegro and Shadow URDFs.

    python python/tools/make_mjcf_fixtures.py     # with the pinned mujoco of python/requirements.txt

MuJoCo's URDF reader needs every mesh file, and the repository keeps the URDFs without their
meshes, so a copy of each URDF is given to MuJoCo with its <visual> elements and mesh
<collision> elements removed, inertia tensors that are not positive definite (the Shadow file's
knuckles have diag(0, 0.1, 0)) replaced by 1e-6 kg m^2 on each axis, and a <mujoco><compiler fusestatic="false"/></mujoco> block (keep
the fixed-joint links as bodies, so every link can be compared by name); MuJoCo loads it and
`mj_saveLastXML` writes the MJCF to crates/orchard-model/tests/data/mjcf/<name>_mujoco.xml.
Nothing else is changed: the joints, limits, bodies and inertias are MuJoCo's reading of the
files.
"""

import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "crates/orchard-model/tests/data/mjcf"


def strip(urdf: Path) -> str:
    tree = ET.parse(urdf)
    robot = tree.getroot()
    for link in robot.iter("link"):
        inertia = link.find("inertial/inertia")
        if inertia is not None:
            diag = [float(inertia.get(k, "0")) for k in ("ixx", "iyy", "izz")]
            if min(diag) <= 0.0:
                for k in ("ixx", "iyy", "izz"):
                    inertia.set(k, "1e-6")
                for k in ("ixy", "ixz", "iyz"):
                    inertia.set(k, "0")
        for v in list(link.findall("visual")):
            link.remove(v)
        for c in list(link.findall("collision")):
            if c.find("geometry/mesh") is not None:
                link.remove(c)
    block = ET.SubElement(robot, "mujoco")
    ET.SubElement(block, "compiler", {"fusestatic": "false", "discardvisual": "true"})
    return ET.tostring(robot, encoding="unicode")


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, file in [("allegro_hand_r", "allegro_hand_r.urdf"), ("shadowhand", "shadowhand.urdf")]:
        with tempfile.TemporaryDirectory() as tmp:
            src = Path(tmp) / file
            src.write_text(strip(ROOT / "tests/data/urdf" / file))
            model = mujoco.MjModel.from_xml_path(str(src))
            dest = OUT / f"{name}_mujoco.xml"
            mujoco.mj_saveLastXML(str(dest), model)
            print(f"{dest.relative_to(ROOT)}: {model.nbody} bodies, {model.njnt} joints (mujoco {mujoco.__version__})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
