#!/usr/bin/env python3
"""Make the three edited BVH copies used by the role-matching tests.

Run from the repository root:

    python3 tests/data/mocap/make_edited_bvh.py

It reads two committed CMU files (3ds Max release, subject 131) and writes,
next to them:

  cmu_131_03_stand_lefttoes.bvh     131_03 frames 0-119, Motionbuilder/Mixamo
                                    style names with "LeftToes"/"RightToes".
  cmu_131_01_stand_daz_endsites.bvh 131_01 frames 840-959, Daz/Poser names,
                                    toe joints replaced by End Sites.
  cmu_131_01_stand_blender.bvh      131_01 frames 870-989, Blender names, toes and
                                    wrists (with everything below) replaced by
                                    End Sites, and Blender-style constant
                                    translation channels on every non-root joint.

The hierarchy is parsed into a tree. OFFSET text and channel names are kept
exactly; motion values are copied as the original text, column by column, so
the number of values on each line always equals the channel total. The added
translation values are copies of the joint's OFFSET text. Output is
deterministic (LF line endings, tab indentation) and overwrites the files.
Standard library only.
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

SRC_131_01 = "cmu_131_01_start_walk_stop_3dsmax.bvh"
SRC_131_03 = "cmu_131_03_start_hop_stop_3dsmax.bvh"


class Node:
    """A ROOT, JOINT or End Site. `cols` holds, for each channel, either the
    source column index (int) or a constant value text (str)."""

    def __init__(self, kind, name):
        self.kind = kind          # "ROOT", "JOINT" or "End Site"
        self.name = name          # None for End Site
        self.offset = None        # OFFSET text after the keyword, as in the source
        self.channels = []        # channel names, as in the source
        self.cols = []
        self.children = []
        self.parent = None

    def walk(self):
        yield self
        for c in self.children:
            yield from c.walk()


class Bvh:
    def __init__(self, root, frame_time_line, frames):
        self.root = root
        self.frame_time_line = frame_time_line  # e.g. "Frame Time: .0083333"
        self.frames = frames                    # list of lists of value texts

    def joints(self):
        return [n for n in self.root.walk() if n.kind != "End Site"]

    def find(self, name):
        for n in self.joints():
            if n.name == name:
                return n
        raise KeyError(name)


def parse(path):
    with open(path, "r", encoding="ascii", newline="") as f:
        text = f.read()
    lines = [ln.strip() for ln in text.replace("\r\n", "\n").replace("\r", "\n").split("\n")]
    i = 0

    def next_line():
        nonlocal i
        while i < len(lines) and lines[i] == "":
            i += 1
        if i >= len(lines):
            raise ValueError("unexpected end of file")
        ln = lines[i]
        i += 1
        return ln

    if next_line() != "HIERARCHY":
        raise ValueError("no HIERARCHY")
    col = 0
    root = None
    stack = []
    while True:
        ln = next_line()
        if ln == "MOTION":
            break
        word = ln.split(None, 1)[0]
        if word in ("ROOT", "JOINT"):
            node = Node(word, ln.split(None, 1)[1].strip())
        elif ln.startswith("End Site") or word == "End":
            node = Node("End Site", None)
        elif ln == "{":
            continue
        elif ln == "}":
            stack.pop()
            continue
        elif word == "OFFSET":
            stack[-1].offset = ln[len("OFFSET"):].strip()
            continue
        elif word == "CHANNELS":
            parts = ln.split()
            n = int(parts[1])
            names = parts[2:]
            if len(names) != n:
                raise ValueError("CHANNELS count mismatch: " + ln)
            stack[-1].channels = names
            stack[-1].cols = list(range(col, col + n))
            col += n
            continue
        else:
            raise ValueError("unexpected line: " + ln)
        if stack:
            node.parent = stack[-1]
            stack[-1].children.append(node)
        else:
            if root is not None:
                raise ValueError("second ROOT")
            root = node
        stack.append(node)
    if stack:
        raise ValueError("unbalanced braces")

    frames_line = next_line()
    if not frames_line.startswith("Frames:"):
        raise ValueError("no Frames line")
    nframes = int(frames_line.split(":", 1)[1])
    ft_line = next_line()
    if not ft_line.startswith("Frame Time:"):
        raise ValueError("no Frame Time line")
    frames = [ln.split() for ln in lines[i:] if ln != ""]
    if len(frames) != nframes:
        raise ValueError("Frames: %d but %d motion lines" % (nframes, len(frames)))
    for k, fr in enumerate(frames):
        if len(fr) != col:
            raise ValueError("frame %d has %d values, expected %d" % (k, len(fr), col))
    return Bvh(root, ft_line, frames)


# ---------------------------------------------------------------- edits

def rename(bvh, mapping):
    names = [j.name for j in bvh.joints()]
    missing = [n for n in names if n not in mapping]
    if missing:
        raise ValueError("no new name for: " + ", ".join(missing))
    for j in bvh.joints():
        j.name = mapping[j.name]
    new = [j.name for j in bvh.joints()]
    if len(set(new)) != len(new):
        raise ValueError("renaming made duplicate names")


def replace_with_end_site(bvh, name):
    """Remove joint `name` and its subtree; its parent gets an End Site whose
    OFFSET is the removed joint's OFFSET, in the same place among the children."""
    j = bvh.find(name)
    p = j.parent
    if p is None:
        raise ValueError("cannot remove the root")
    es = Node("End Site", None)
    es.offset = j.offset
    es.parent = p
    p.children[p.children.index(j)] = es


def add_blender_translations(bvh):
    """Every non-root joint gets CHANNELS 6: Xposition Yposition Zposition, then
    its original rotation channels; the position values are its OFFSET."""
    for j in bvh.joints():
        if j.kind == "ROOT":
            continue
        if any(c.endswith("position") for c in j.channels):
            raise ValueError(j.name + " already has position channels")
        off = j.offset.split()
        if len(off) != 3:
            raise ValueError("bad OFFSET on " + j.name)
        j.channels = ["Xposition", "Yposition", "Zposition"] + j.channels
        j.cols = off + j.cols


# ---------------------------------------------------------------- output

def write(bvh, path, first, count):
    if first + count > len(bvh.frames):
        raise ValueError("not enough frames")
    out = ["HIERARCHY"]

    def emit(node, depth):
        ind = "\t" * depth
        if node.kind == "End Site":
            out.append(ind + "End Site")
        else:
            out.append(ind + node.kind + " " + node.name)
        out.append(ind + "{")
        out.append(ind + "\tOFFSET " + node.offset)
        if node.kind != "End Site":
            out.append(ind + "\tCHANNELS %d %s" % (len(node.channels), " ".join(node.channels)))
            for c in node.children:
                emit(c, depth + 1)
        out.append(ind + "}")

    emit(bvh.root, 0)
    cols = []
    for n in bvh.root.walk():
        if n.kind != "End Site":
            if len(n.cols) != len(n.channels):
                raise AssertionError("columns/channels mismatch on " + n.name)
            cols.extend(n.cols)
    out.append("MOTION")
    out.append("Frames: %d" % count)
    out.append(bvh.frame_time_line)
    for fr in bvh.frames[first:first + count]:
        out.append(" ".join(fr[c] if isinstance(c, int) else c for c in cols))
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("\n".join(out) + "\n")
    return os.path.getsize(path)


# ---------------------------------------------------------------- name maps

def cmu_right(name):
    """The right-side CMU 3ds Max name for a left-side one."""
    if name.startswith("Left"):
        return "Right" + name[4:]
    if name.startswith("l"):
        return "r" + name[1:]
    if name.startswith("L"):
        return "R" + name[1:]
    raise ValueError(name)


def sides(common, left, right_of):
    """Full map: `common`, `left`, and `left` mirrored (source names by
    cmu_right, new names by `right_of`)."""
    m = dict(common)
    for src, dst in left.items():
        m[src] = dst
        m[cmu_right(src)] = right_of(dst)
    return m


MB_NAMES = sides(
    {"Hips": "Hips", "lowerback": "LowerBack", "Chest": "Spine", "Chest2": "Spine1",
     "lowerneck": "Neck", "Neck": "Neck1", "Head": "Head"},
    {"LHipJoint": "LHipJoint", "LeftHip": "LeftUpLeg", "LeftKnee": "LeftLeg",
     "LeftAnkle": "LeftFoot", "LeftToe": "LeftToes", "LeftCollar": "LeftShoulder",
     "LeftShoulder": "LeftArm", "LeftElbow": "LeftForeArm", "LeftWrist": "LeftHand",
     "lhand": "LeftFingerBase", "LFingers": "LeftHandIndex1", "LThumb": "LThumb"},
    lambda d: "Right" + d[4:] if d.startswith("Left") else "R" + d[1:],
)

DAZ_NAMES = sides(
    {"Hips": "hip", "lowerback": "abdomen", "Chest": "chest", "Chest2": "chestUpper",
     "lowerneck": "neck", "Neck": "neckUpper", "Head": "head"},
    {"LHipJoint": "lButtock", "LeftHip": "lThigh", "LeftKnee": "lShin",
     "LeftAnkle": "lFoot", "LeftCollar": "lCollar", "LeftShoulder": "lShldr",
     "LeftElbow": "lForeArm", "LeftWrist": "lHand", "lhand": "lCarpal1",
     "LFingers": "lIndex1", "LThumb": "lThumb1"},
    lambda d: "r" + d[1:],
)

BLENDER_NAMES = sides(
    {"Hips": "pelvis", "lowerback": "spine", "Chest": "spine.001", "Chest2": "spine.002",
     "lowerneck": "neck", "Neck": "neck.001", "Head": "head"},
    {"LHipJoint": "pelvis.L", "LeftHip": "thigh.L", "LeftKnee": "shin.L",
     "LeftAnkle": "foot.L", "LeftCollar": "shoulder.L", "LeftShoulder": "upper_arm.L",
     "LeftElbow": "forearm.L"},
    lambda d: d[:-2] + ".R",
)


def main():
    src01 = os.path.join(HERE, SRC_131_01)
    src03 = os.path.join(HERE, SRC_131_03)

    # 1. Motionbuilder/Mixamo names, toes called LeftToes/RightToes.
    b = parse(src03)
    rename(b, MB_NAMES)
    p = os.path.join(HERE, "cmu_131_03_stand_lefttoes.bvh")
    print("%s %d" % (p, write(b, p, 0, 120)))

    # 2. Daz/Poser names; toe joints become End Sites on the feet.
    b = parse(src01)
    for toe in ("LeftToe", "RightToe"):
        replace_with_end_site(b, toe)
    rename(b, DAZ_NAMES)
    p = os.path.join(HERE, "cmu_131_01_stand_daz_endsites.bvh")
    print("%s %d" % (p, write(b, p, 840, 120)))

    # 3. Blender names; no toes, no wrists/hands; constant translation channels.
    b = parse(src01)
    for j in ("LeftToe", "RightToe", "LeftWrist", "RightWrist"):
        replace_with_end_site(b, j)
    rename(b, BLENDER_NAMES)
    add_blender_translations(b)
    p = os.path.join(HERE, "cmu_131_01_stand_blender.bvh")
    print("%s %d" % (p, write(b, p, 870, 120)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
