"""Hostile input files for the hardening tests: bad parameter files and URDFs, a FIFO, a folder, a dangling link.

Each is an example of a class of bad input a user (or an attacker) can give; the tests beside the modules they
harden (the command line, the Python API's errors) feed them in and check the one-line error.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from zrm_pin import TABLE_I
from zrm_pin.model.urdf import urdf_string

GOOD_URDF = urdf_string(TABLE_I)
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
    "good.toml": b"g = 0.0\n",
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
