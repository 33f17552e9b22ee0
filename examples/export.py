"""The arm in other tools: its MuJoCo model (MJCF), and MuJoCo replaying zrm_pin's motor torques of Fig. 5 on it.

Run: python examples/export.py
"""

import xml.etree.ElementTree as ET

import zrm_pin
from zrm_pin import Arm
from zrm_pin.crosscheck import crosscheck


def main() -> None:
    arm = Arm.exact()
    xml = zrm_pin.mjcf_string(arm)  # the closures as `connect` equalities, motors on j1..j3
    root = ET.fromstring(xml)
    closures = [c.get("name") for c in root.iter("connect")]
    motors = [m.get("joint") for m in root.iter("motor")]
    print(f"MJCF: {len(xml)} characters, loop closures {closures}, motors on {motors}")
    check = crosscheck(arm)  # the three motions of Fig. 5, open loop, and the models at random configurations
    print("MuJoCo agrees with zrm_pin:", check.agrees)
    print(check.text())


if __name__ == "__main__":
    main()
