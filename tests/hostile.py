"""Hostile input files for the hardening tests: bad parameter files and URDFs, a FIFO, a folder, a dangling link.

Each is an example of a class of bad input a user (or an attacker) can give; the tests beside the modules they
harden (the command line, the Python API's errors) feed them in and check the one-line error.
"""

from __future__ import annotations

import os
import re
from dataclasses import replace
from pathlib import Path

import pytest

from zrm_pin import TABLE_I
from zrm_pin.model.parameter_file import params_to_toml
from zrm_pin.model.urdf import urdf_string

GOOD_URDF = urdf_string(TABLE_I)
_INERTIAL = '<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'


def _joint(name: str, parent: str, child: str, x: float = 0.0) -> str:
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{x} 0 0"/><axis xyz="0 0 1"/></joint>')


def _without_closures(text: str, *names: str) -> str:
    for name in names:
        text = re.sub(rf'  <zrm_loop_closure name="{name}"[^\n]*\n', "", text)
    return text


def _joint_block(text: str, name: str) -> str:
    return re.search(rf'<joint name="{name}".*?</joint>', text, re.S).group(0)


def _edit_joint(text: str, name: str, old: str, new: str) -> str:
    block = _joint_block(text, name)
    return text.replace(block, block.replace(old, new))


#: A serial 3-link arm dressed as the mechanism: three link sets and one trivial closure (a point with itself).
SERIAL_ARM = ('<robot name="serial"><link name="base_link"/>'
              + "".join(f'<link name="link{i}">{_INERTIAL}</link>' for i in (1, 2, 3))
              + _joint("j1", "base_link", "link1") + _joint("j2", "link1", "link2", 0.5)
              + _joint("j3", "link2", "link3", 0.5)
              + '<zrm_link_set set="1" links="link1"/><zrm_link_set set="2" links="link2"/>'
              '<zrm_link_set set="3" links="link3"/>'
              '<zrm_loop_closure name="T" link1="link3" xyz1="0 0 0" link2="link3" xyz2="0 0 0"/>'
              '<zrm_end_effector link="link3" xyz="0.3 0 0"/></robot>')


def chain_urdf(n: int, leaf_first: bool = False) -> str:
    """Return a URDF of ``n`` links in one chain (no closures), its joints listed root-first or leaf-first."""
    links = "".join(f'<link name="c{i}"/>' for i in range(n))
    order = range(n - 1, 0, -1) if leaf_first else range(1, n)
    return f'<robot name="chain">{links}' + "".join(_joint(f"q{i}", f"c{i - 1}", f"c{i}") for i in order) + "</robot>"
_J5 = re.search(r'<joint name="j5".*?</joint>', GOOD_URDF, re.S).group(0)
_BOMB = ('<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa">'
         + "".join(f'<!ENTITY {chr(98 + i)} "' + f"&{chr(97 + i)};" * 10 + '">' for i in range(8))
         + ']><robot name="&i;"/>')
_XXE = GOOD_URDF.replace('<?xml version="1.0"?>',
                          '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/passwd">]>', 1
                          ).replace('<robot name="zrm"', '<robot name="&x;"', 1)

#: Input files written into the data folder: name -> bytes (FIFO, folder and links are made separately).
FILES: dict[str, bytes] = {
    "neg_mass.toml": b"m = [1, 1, -1, 1, 1, 1, 1, 1, 1]\n",
    "shared.toml": b"l = [0.5, 0.18, 0.2, 0.51, 0.46, 0.5, 0.2, 0.46, 0.3]\n",
    "not_toml.toml": b"this is = not toml [\n",
    "unknown.toml": b"foo = 1\n",
    "empty.toml": b"",
    "blank.toml": b"   \n\n",
    "binary.toml": b"\xff\xfe\x00\x01",
    "string.toml": b'g = "9.81"\n',
    "short.toml": b"m = [1, 1, 1]\n",
    "nan_g.toml": b"g = nan\n",
    "inf_g.toml": b"g = inf\n",
    "neg_g.toml": b"g = -1\n",
    "zero_inertia.toml": b"I = [0, 1, 1, 1, 1, 1, 1, 1, 1]\n",
    "bool.toml": b"g = true\n",
    "huge.toml": b"lc = [1e300, 0, 0, 0, 0, 0, 0, 0, 0]\n",
    "tiny.toml": b"l = [1e-300, 0.18, 0.2, 1e-300, 0.46, 1e-300, 0.2, 0.46, 0.3]\n",
    "big_mass.toml": b"m = [1e300, 1.45, 2.0, 1.5, 0.7, 1.5, 1.15, 0.5, 0.25]\n",
    "too_large.toml": b"#" * 70_000 + b"\n",
    "good.toml": params_to_toml(replace(TABLE_I, g=0.0)).encode(),
    # URDFs (Python API: no CLI option takes a URDF)
    "two_parents.urdf": GOOD_URDF.replace("</robot>", _J5.replace('name="j5"', 'name="jx"') + "</robot>").encode(),
    "cycle.urdf": b'<robot name="x"><link name="b"/><link name="a"/><link name="c"/>'
                  b'<joint name="j1" type="revolute"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/></joint>'
                  b'<joint name="j2" type="revolute"><parent link="c"/><child link="a"/><axis xyz="0 0 1"/></joint>'
                  b"</robot>",
    "xxe.urdf": _XXE.encode(),
    "bomb.urdf": _BOMB.encode(),
    "bomb16.urdf": _BOMB.replace('version="1.0"?>', 'version="1.0" encoding="UTF-16"?>').encode("utf-16"),
    "xxe16.urdf": _XXE.replace('version="1.0"?>', 'version="1.0" encoding="UTF-16"?>').encode("utf-16"),
    "empty.urdf": b"",
    "not_xml.urdf": b"hello, robot",
    "wrong_root.urdf": b"<foo/>",
    "no_closures.urdf": b'<robot name="x"><link name="a"/></robot>',
    "nan_mass.urdf": re.sub(r'<mass value="[^"]*"', '<mass value="nan"', GOOD_URDF, count=1).encode(),
    "neg_mass.urdf": re.sub(r'<mass value="[^"]*"', '<mass value="-1"', GOOD_URDF, count=1).encode(),
    "bad_origin.urdf": re.sub(r'<origin xyz="[^"]*"', '<origin xyz="a b c"', GOOD_URDF, count=1).encode(),
    "prismatic.urdf": GOOD_URDF.replace('type="revolute"', 'type="prismatic"', 1).encode(),
    "base_in_set.urdf": GOOD_URDF.replace('links="link1 ', 'links="base_link link1 ', 1).encode(),
    "open_loop.urdf": re.sub(r'(<zrm_loop_closure name="R"[^>]*xyz2=")[^"]*"', r'\g<1>0.25 0.0 0.0"',
                             GOOD_URDF).encode(),
    "too_large.urdf": b"<robot>" + b" " * (1 << 20) + b"</robot>",
    # parameter files a parser or a float cannot take as they are
    "deep_array.toml": b"g = " + b"[" * 5000 + b"]" * 5000 + b"\n",
    "deep_table.toml": b"g = " + b"{a = " * 3000 + b"1" + b"}" * 3000 + b"\n",
    "nested_list.toml": b"m = [[1], [1], [1], [1], [1], [1], [1], [1], [1]]\n",
    "table_value.toml": b"[l]\na = 1\n",
    "int_400_digits.toml": b"g = " + b"9" * 400 + b"\n",
    "int_5000_digits.toml": b"g = " + b"9" * 5000 + b"\n",
    "int_in_list.toml": b"m = [" + b"7" * 400 + b", 1, 1, 1, 1, 1, 1, 1, 1]\n",
    "long_key.toml": b"k" * 20_000 + b" = 1\n",
    "mass_1e6.toml": params_to_toml(replace(TABLE_I, m=(1e6, *TABLE_I.m[1:]))).encode(),
    # URDFs that are safe XML trees but not the zero-reaction mechanism
    "two_closures.urdf": _without_closures(GOOD_URDF, "W").encode(),
    "one_closure.urdf": _without_closures(GOOD_URDF, "U", "W").encode(),
    "serial_arm.urdf": SERIAL_ARM.encode(),
    "renamed_joint.urdf": GOOD_URDF.replace('joint name="j5"', 'joint name="elbow"').encode(),
    "renamed_links.urdf": GOOD_URDF.replace('"link7"', '"forearm"').replace(" link7 ", " forearm ").encode(),
    "no_inertial.urdf": re.sub(r'(<link name="link4">)\s*<inertial>.*?</inertial>', r"\1", GOOD_URDF,
                               flags=re.S).encode(),
    "two_inertials.urdf": GOOD_URDF.replace('<link name="link4">', f'<link name="link4">{_INERTIAL}').encode(),
    "wrong_parent.urdf": _edit_joint(GOOD_URDF, "j4", '<parent link="link2"/>', '<parent link="link3"/>').encode(),
    "wrong_set.urdf": GOOD_URDF.replace('links="link1 link4 link6"', 'links="link1 link6"')
                      .replace('links="link2 link5 link8"', 'links="link2 link4 link5 link8"').encode(),
    "two_sets.urdf": GOOD_URDF.replace('links="link2 link5 link8"', 'links="link2 link4 link5 link8"').encode(),
    "motor_off_axis.urdf": _edit_joint(GOOD_URDF, "j2", '<origin xyz="0.0 0 0"', '<origin xyz="0.1 0 0"').encode(),
    "motor_turned.urdf": _edit_joint(GOOD_URDF, "j3", 'rpy="0 0 0"', 'rpy="0 0 0.5"').encode(),
    "tip_on_link5.urdf": GOOD_URDF.replace('<zrm_end_effector link="link9"', '<zrm_end_effector link="link5"')
                         .encode(),
    "two_tips.urdf": GOOD_URDF.replace("</robot>", '<zrm_end_effector link="link9" xyz="0 0 0"/></robot>').encode(),
    "closure_one_link.urdf": GOOD_URDF.replace('link2="link9" xyz2', 'link2="link8" xyz2').encode(),
    "closure_twice.urdf": GOOD_URDF.replace('link1="link6"', 'link1="link4"').replace('link2="link7"', 'link2="link5"')
                          .encode(),
    "closure_off_point.urdf": GOOD_URDF.replace('link2="link9" xyz2="0.2 0.0 0.0"', 'link2="link9" xyz2="0.2 0.01 0.0"')
                              .encode(),
    "joint_turned.urdf": _edit_joint(GOOD_URDF, "j4", 'rpy="0 0 0"', 'rpy="0 0 0.3"').encode(),
    "mass_beyond.urdf": re.sub(r'<mass value="[^"]*"', '<mass value="2e6"', GOOD_URDF, count=1).encode(),
    "inertia_zero.urdf": re.sub(r'izz="[^"]*"', 'izz="0"', GOOD_URDF, count=1).encode(),
    "long_name.urdf": GOOD_URDF.replace('joint name="j7"', f'joint name="{"x" * 100_000}"').encode(),
    "chain_1mib.urdf": chain_urdf(7000, leaf_first=True).encode(),
}


@pytest.fixture
def dirs(tmp_path, monkeypatch):
    """A data folder with the bad files, an empty output folder and an empty working folder."""
    data, out, cwd = tmp_path / "data", tmp_path / "out", tmp_path / "cwd"
    for d in (data, out, cwd):
        d.mkdir()
    for name, raw in FILES.items():
        (data / name).write_bytes(raw)
    (data / "folder.toml").mkdir()
    os.mkfifo(data / "fifo.toml")
    os.mkfifo(data / "fifo.urdf")
    (data / "dangling.toml").symlink_to(data / "nowhere.toml")
    monkeypatch.chdir(cwd)
    return data, out, cwd


def listing(*folders: Path) -> list[str]:
    return sorted(str(p) for d in folders for p in d.rglob("*"))
