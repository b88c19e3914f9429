"""URDF mutation fuzzing for ``load_model``: the generator, a crash-proof runner, the tally.

Each mutated file is loaded in a worker subprocess (many files per worker, so Python and
Pinocchio start once), so a segfault or an abort is a counted crash, not a dead test run,
and a per-file deadline turns a hang into a counted hang. Outcomes per case:

``refused``          an NdoError subclass with a message (what bad files should get);
``loaded``           a model that agrees with the file (see ``silent`` below);
``crash``            the worker died on a signal while loading the file;
``hang``             no answer within the deadline;
``other``            any other exception (TypeError, RuntimeError, MemoryError, ...);
``silent``           loaded, but the model disagrees with the file: the moving bodies' total
                     mass is not the file's, or a number in an ``<inertial>`` is one urdfdom
                     cannot read (this oracle is written here, apart from ndo_pin's).

Run by ``tests/test_fuzz_urdf.py``; ``python tests/_fuzz_urdf.py N`` prints the tally of N
mutations per category.
"""

from __future__ import annotations

import os
import random
import re
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path

from _fuzz_workers import ROOT, run_in_workers
from _fuzz_workers import table as table_of
from _fuzz_workers import tally as tally_by

CATEGORIES = ("numbers", "deletions", "structure", "encodings", "entities", "sizes")
OUTCOMES = ("refused", "loaded", "crash", "hang", "other", "silent")
BAD_OUTCOMES = ("crash", "hang", "other", "silent")
ROBOTS = ("arm3r", "ur5", "panda", "xarm7", "kinova", "z1")
_DEADLINE = 60.0  # [s] per file (a loaded 5,000-link tree takes well under 1 s)

NUMBER_VALUES = [
    " 2.0 ", "2.0 ", " 2.0", "1_000", "nan", "NaN", "inf", "-inf", "abc", "", "1,0", "1e308",
    "-1e308", "1e400", "1e-400", "-1", "0", "-0", "0x10", "+.5", "1e300", "-1e300", "\u0663",
    "1.5.", "5e", "1e+", "2\u00a0", "1" * 400, "1e-310", "3.4028235e38", "--1", "1e5000",
]  # fmt: skip


def _base_texts() -> dict[str, str]:
    from example_robot_data.robots_loader import ROBOTS as LOADERS
    from example_robot_data.robots_loader import getModelPath

    texts = {"arm3r": (ROOT / "urdf" / "arm3r.urdf").read_text()}
    for name in ROBOTS[1:]:
        loader = LOADERS[name]
        sub = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
        texts[name] = (Path(getModelPath(sub)) / sub).read_text()
    return texts


def _tree(text: str) -> ET.Element:
    return ET.fromstring(text.encode())


def _text(root: ET.Element) -> str:
    return ET.tostring(root, encoding="unicode")


def _numbers(rng: random.Random, text: str) -> str:
    root = _tree(text)
    slots = [
        (el, key)
        for el in root.iter()
        for key in el.attrib
        if key in ("value", "xyz", "rpy", "lower", "upper", "effort", "velocity")
        or key.startswith("i")
    ]
    inertial = [(el, key) for el, key in slots if el.tag in ("mass", "inertia")]
    for _ in range(rng.choice((1, 1, 2, 3))):
        # Half the time an <inertial> value: the ones urdfdom loses silently.
        element, key = rng.choice(inertial if rng.random() < 0.5 else slots)
        value = rng.choice(NUMBER_VALUES)
        if key in ("xyz", "rpy") and rng.random() < 0.7:
            parts = element.get(key).split() or ["0", "0", "0"]
            parts[rng.randrange(len(parts))] = value
            value = " ".join(parts)
        element.set(key, value)
    return _text(root)


def _deletions(rng: random.Random, text: str) -> str:
    root = _tree(text)
    parents = {child: parent for parent in root.iter() for child in parent}
    tags = ("link", "joint", "inertial", "mass", "inertia", "origin", "parent", "child", "axis",
            "limit")  # fmt: skip
    candidates = [el for el in root.iter() if el.tag in tags]
    for _ in range(rng.choice((1, 1, 2))):
        element = rng.choice(candidates)
        if rng.random() < 0.5 and element.attrib:
            del element.attrib[rng.choice(sorted(element.attrib))]
        elif element in parents and element in list(parents[element]):
            parents[element].remove(element)
    return _text(root)


def _joint(name: str, parent: str, child: str, kind: str = "revolute") -> ET.Element:
    joint = ET.Element("joint", name=name, type=kind)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    ET.SubElement(joint, "axis", xyz="0 0 1")
    ET.SubElement(joint, "limit", effort="1", velocity="1", lower="-1", upper="1")
    return joint


def _structure(rng: random.Random, text: str) -> str:
    root = _tree(text)
    links = [el.get("name") for el in root.findall("link")]
    joints = root.findall("joint")
    choice = rng.randrange(9)
    if choice == 0:  # a cycle: a joint back to an earlier link
        root.append(_joint("fuzz_loop", links[-1], links[rng.randrange(len(links) - 1)]))
    elif choice == 1:  # a duplicated name
        copy = ET.fromstring(ET.tostring(rng.choice(root.findall(rng.choice(("link", "joint"))))))
        root.append(copy)
    elif choice == 2:  # a self-loop
        link = rng.choice(links)
        root.append(_joint("fuzz_self", link, link))
    elif choice == 3:  # parent and child swapped
        joint = rng.choice(joints)
        parent, child = joint.find("parent"), joint.find("child")
        parent.attrib["link"], child.attrib["link"] = child.get("link"), parent.get("link")
    elif choice == 4:  # a joint to a link that does not exist
        root.append(_joint("fuzz_ghost", rng.choice(links), "no_such_link"))
    elif choice == 5:  # a second root
        ET.SubElement(root, "link", name="fuzz_orphan")
    elif choice == 6:  # an unknown or exotic joint type
        rng.choice(joints).set("type", rng.choice(("wobbly", "floating", "planar", "", "fixed")))
    elif choice == 7:  # the ROS blocks, with joints inside them
        trans = ET.SubElement(root, "transmission", name="t")
        ET.SubElement(trans, "joint", name=rng.choice(joints).get("name"))
        ros2 = ET.SubElement(root, "ros2_control", name="r", type="system")
        ET.SubElement(ros2, "joint", name="not_a_joint_of_the_robot")
        ET.SubElement(root, "gazebo", reference=rng.choice(links))
    else:  # a joint nested in a link, and a link nested in a joint (ignored by urdfdom)
        rng.choice(root.findall("link")).append(_joint("fuzz_nested", links[0], links[-1]))
    return _text(root)


def _encodings(rng: random.Random, text: str) -> bytes:
    body = re.sub(r"^<\?xml[^>]*\?>\s*", "", text)
    name = rng.choice(("bras_é", "腕", "link🤖", "naïve", "a\u0301"))
    renamed = body.replace('"' + _tree(text).findall("link")[-1].get("name") + '"', f'"{name}"')
    choice = rng.randrange(7)
    if choice == 0:
        return b'<?xml version="1.0" encoding="ISO-8859-1"?>\n' + renamed.encode(
            "latin-1", "replace"
        )
    if choice == 1:  # latin-1 bytes, no declaration: invalid UTF-8
        return renamed.encode("latin-1", "replace")
    if choice == 2:
        return (
            '<?xml version="1.0" encoding="UTF-16"?>\n'.encode("utf-16")
            + renamed.encode("utf-16")[2:]
        )
    if choice == 3:
        return b"\xef\xbb\xbf" + renamed.encode()
    if choice == 4:  # a stray invalid byte
        data = bytearray(renamed.encode())
        data.insert(rng.randrange(len(data)), rng.choice((0x00, 0xFF, 0xC3, 0x80)))
        return bytes(data)
    if choice == 5:
        return renamed.encode()
    return renamed.replace("<robot", "<robot\x01", 1).encode()


def _entities(rng: random.Random, text: str) -> str:
    body = re.sub(r"^<\?xml[^>]*\?>\s*", "", text)
    mass = re.search(r'<mass value="([^"]*)"', body)
    use = body if mass is None else body.replace(mass.group(0), '<mass value="&m;"', 1)
    choice = rng.randrange(5)
    if choice == 0:
        return f'<!DOCTYPE robot [<!ENTITY m "{mass.group(1) if mass else 1}">]>\n{use}'
    if choice == 1:
        return f'<!DOCTYPE robot [<!ENTITY m SYSTEM "file:///etc/hostname">]>\n{use}'
    if choice == 2:
        lol = "".join(f'<!ENTITY l{i} "{"&l" + str(i - 1) + ";" * 10}">' for i in range(1, 10))
        return f'<!DOCTYPE robot [<!ENTITY l0 "lol">{lol}<!ENTITY m "&l9;">]>\n{use}'
    if choice == 3:
        return use  # an undefined entity
    return f'<!DOCTYPE robot [<!ENTITY % p "x"> %p;]>\n{body}'


def _sizes(rng: random.Random, text: str) -> str:
    choice = rng.randrange(5)
    root = _tree(text)
    if choice == 0:  # a comment beyond the file-size bound, or within it
        size = rng.choice((10_500_000, 2_000_000))
        return text.replace("</robot>", "<!--" + "x" * size + "--></robot>")
    if choice == 1:  # a long chain of fixed links
        count = rng.choice((600, 1500, 5000))
        last = root.findall("link")[-1].get("name")
        for i in range(count):
            ET.SubElement(root, "link", name=f"fz{i}")
            root.append(_joint(f"fzj{i}", last if i == 0 else f"fz{i - 1}", f"fz{i}", "fixed"))
        return _text(root)
    if choice == 2:  # many moving joints
        last = root.findall("link")[-1].get("name")
        for i in range(rng.choice((130, 400))):
            link = ET.SubElement(root, "link", name=f"fz{i}")
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "mass", value="1")
            ET.SubElement(inertial, "inertia", ixx="1", iyy="1", izz="1", ixy="0", ixz="0", iyz="0")
            root.append(_joint(f"fzj{i}", last if i == 0 else f"fz{i - 1}", f"fz{i}"))
        return _text(root)
    if choice == 3:  # a very long name
        link = root.findall("link")[-1]
        return _text(root).replace(f'"{link.get("name")}"', '"' + "n" * 100_000 + '"')
    return text.replace("</robot>", "<gazebo>" + "<p/>" * 200_000 + "</gazebo></robot>")


MUTATORS = {
    "numbers": _numbers,
    "deletions": _deletions,
    "structure": _structure,
    "encodings": _encodings,
    "entities": _entities,
    "sizes": _sizes,
}


def write_cases(folder: Path, per_category: int, seed: int) -> list[tuple[str, Path]]:
    """(category, file) for ``per_category`` seeded mutations of each category."""
    rng = random.Random(seed)
    texts = _base_texts()
    cases = []
    for category in CATEGORIES:
        count = per_category if category != "sizes" else max(5, per_category // 4)
        for i in range(count):
            robot = rng.choice(ROBOTS)
            data = MUTATORS[category](rng, texts[robot])
            path = folder / f"{category}_{i}_{robot}.urdf"
            path.write_bytes(data if isinstance(data, bytes) else data.encode())
            cases.append((category, path))
    return cases


WORKER = r"""
import json, re, sys, traceback, warnings
import xml.etree.ElementTree as ET
import ndo_pin

NUMBER = re.compile(r"[ \t\n\r\f\v]*[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?", re.ASCII)

def readable(text):
    if text is None or not NUMBER.fullmatch(text):
        return False
    value = float(text)
    mantissa = re.split("[eE]", text)[0]
    finite = value not in (float("inf"), float("-inf"))
    return finite and (value != 0 or not re.search("[1-9]", mantissa))

def oracle(path, model):
    # The file's mass on moving bodies, and unreadable inertial numbers, by this worker alone.
    root = ET.parse(path).getroot()
    fixed = {}
    for joint in root.findall("joint"):
        if joint.get("type") == "fixed":
            parent, child = joint.find("parent").get("link"), joint.find("child").get("link")
            fixed.setdefault(parent, []).append(child)
    children = {j.find("child").get("link") for j in root.findall("joint")}
    base = [l.get("name") for l in root.findall("link") if l.get("name") not in children][0]
    welded, stack = {base}, [base]
    while stack:
        for child in fixed.get(stack.pop(), []):
            welded.add(child); stack.append(child)
    total = 0.0
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        for element in inertial.iter():
            for key, value in element.attrib.items():
                pieces = [value] if element.tag != "origin" else [p for p in value.split(" ") if p]
                if not all(readable(p) for p in pieces):
                    return f"unreadable {element.tag} {key}={value!r} was accepted"
        if link.get("name") not in welded:
            total += float(inertial.find("mass").get("value"))
    built = sum(model.inertias[j].mass for j in range(1, model.njoints))
    if abs(built - total) > 1e-9 * max(1.0, abs(total)):
        return f"model mass {built} kg, file {total} kg"
    return None

warnings.simplefilter("ignore")
if sys.argv[1] == "pinocchio":  # the raw parser, to show that the harness sees its crashes
    import pinocchio
    load = pinocchio.buildModelFromUrdf
else:
    load = ndo_pin.load_model
for line in open(sys.argv[2], encoding="utf-8"):
    index, path = line.rstrip("\n").split("\t")
    print(json.dumps({"start": int(index)}), flush=True)
    try:
        model = load(path)
        problem = oracle(path, model)
        result = {"outcome": "silent", "detail": problem} if problem else {"outcome": "loaded"}
    except ndo_pin.NdoError as exc:
        result = {"outcome": "refused" if str(exc) else "other", "detail": str(exc)[:300]}
    except BaseException as exc:
        result = {"outcome": "other", "detail": f"{type(exc).__name__}: {exc}"[:300]}
    result["index"] = int(index)
    print(json.dumps(result), flush=True)
"""


def run_cases(cases: list[tuple[str, Path]], loader: str = "ndo_pin") -> list[dict]:
    """Load every case in worker subprocesses; a crash or hang restarts the worker.

    Args:
        cases: (category, file) pairs.
        loader: ``"ndo_pin"`` (``load_model``) or ``"pinocchio"`` (``buildModelFromUrdf``).
    """
    results = run_in_workers(
        len(cases), lambda i: (str(cases[i][1]),), WORKER, (loader,), cases[0][1].parent,
        _DEADLINE,
    )  # fmt: skip
    return [{**results[i], "category": cases[i][0], "file": cases[i][1].name} for i in results]


def tally(results: list[dict]) -> dict[str, Counter]:
    return tally_by(results, CATEGORIES)


def table(counts: dict[str, Counter]) -> str:
    return table_of(counts, OUTCOMES, 9)


def fuzz(per_category: int, seed: int = 0) -> tuple[dict[str, Counter], list[dict]]:
    with tempfile.TemporaryDirectory(prefix="ndo-fuzz-") as folder:
        results = run_cases(write_cases(Path(folder), per_category, seed))
    return tally(results), results


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 50
    counts, results = fuzz(n, int(sys.argv[2]) if len(sys.argv) > 2 else 0)
    print(table(counts))
    for result in results:
        if result["outcome"] in BAD_OUTCOMES:
            print(result)
