#!/usr/bin/env python3
"""Writes the hand-made seed inputs of the fuzz corpora (tests/fuzz/corpus/<target>/seed_*).

The seeds are small valid files of each format plus edge cases (empty, truncated, huge counts,
NaN); the fuzzer's own finds are merged in with -merge=1 (scripts/fuzz.sh --merge). Run from the
repository root: python3 tests/fuzz/make_seeds.py
"""
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "data")


def put(target, name, data):
    d = os.path.join(ROOT, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, "seed_" + name), "wb") as f:
        f.write(data)


def pcd_header(fields, sizes, types, counts, width, height, points, data, viewpoint="0 0 0 1 0 0 0"):
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            f"FIELDS {fields}\nSIZE {sizes}\nTYPE {types}\nCOUNT {counts}\n"
            f"WIDTH {width}\nHEIGHT {height}\nVIEWPOINT {viewpoint}\nPOINTS {points}\nDATA {data}\n")


def lzf_literal(raw):
    """LZF stream made of literal runs only (control byte n-1 < 32, then n bytes)."""
    out = bytearray()
    for i in range(0, len(raw), 32):
        chunk = raw[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def pcd_seeds():
    pts = [(0.5, 1.0, 2.0), (-1.0, 0.25, 3.0), (1.5, -2.0, 0.5)]
    h = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, 3, "ascii")
    put("pcd", "ascii_xyz.pcd", h + "".join(f"{x} {y} {z}\n" for x, y, z in pts))
    h = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, 3, "binary", "1 2 3 0.7071068 0 0.7071068 0")
    put("pcd", "binary_xyz.pcd", h.encode() + b"".join(struct.pack("<3f", *p) for p in pts))
    # x y z rgb (float-packed colour) + a padding field, organized 2 x 2 with a NaN point.
    h = pcd_header("x y z rgb _", "4 4 4 4 1", "F F F F U", "1 1 1 1 3", 2, 2, 4, "binary")
    nan = float("nan")
    recs = [(0, 0, 1, 0.0), (nan, nan, nan, 0.0), (1, 1, 1, 0.0), (2, 0, 1, 0.0)]
    put("pcd", "binary_organized.pcd",
        h.encode() + b"".join(struct.pack("<4f", *r) + b"\0\0\0" for r in recs))
    # binary_compressed: u32 compressed size, u32 raw size, LZF data; fields stored one after the other.
    soa = b"".join(b"".join(struct.pack("<f", p[d]) for p in pts) for d in range(3))
    comp = lzf_literal(soa)
    h = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, 3, "binary_compressed")
    put("pcd", "compressed_xyz.pcd", h.encode() + struct.pack("<II", len(comp), len(soa)) + comp)
    # x y z as doubles with intensity and a count-3 normal field (ascii).
    h = pcd_header("x y z intensity normal", "8 8 8 2 4", "F F F U F", "1 1 1 1 3", 2, 1, 2, "ascii")
    put("pcd", "ascii_double_fields.pcd", h + "1 2 3 7 0 0 1\n-1 -2 -3 65535 1 0 0\n")
    put("pcd", "empty.pcd", b"")
    put("pcd", "header_only.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 0, 1, 0, "ascii"))
    put("pcd", "huge_points.pcd",
        pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 4000000000, 1, 4000000000, "binary").encode() + b"\0" * 24)
    put("pcd", "huge_compressed.pcd",
        pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, 1, "binary_compressed").encode()
        + struct.pack("<II", 0xFFFFFFF0, 0xFFFFFFF0) + b"\0" * 8)
    put("pcd", "nan_viewpoint.pcd",
        pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, 1, "ascii", "nan 0 0 1 0 0 0") + "1 2 3\n")
    put("pcd", "zero_quaternion.pcd",
        pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, 1, "ascii", "0 0 0 0 0 0 0") + "1 2 3\n")
    put("pcd", "truncated_binary.pcd", h.encode()[:-1])
    with open(os.path.join(DATA, "fixtures", "pcl", "octants.pcd"), "rb") as f:
        put("pcd", "octants.pcd", f.read())
    put("pcd", "v05_no_viewpoint.pcd",
        "VERSION .5\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 1\n")


def tum_seeds():
    with open(os.path.join(DATA, "sequences", "slambook2_living_room", "pcd_stride2",
                           "trajectory_tum.txt")) as f:
        lines = f.read().splitlines()
    put("tum", "bundled.txt", "\n".join(lines) + "\n")
    put("tum", "one_pose.txt", lines[1] + "\n")
    put("tum", "comments_blank.txt", "# c\n\n  \n0 0 0 0 0 0 0 1\n")
    put("tum", "empty.txt", "")
    put("tum", "nan.txt", "0 nan 0 0 0 0 0 1\n")
    put("tum", "inf.txt", "0 0 inf 0 0 0 0 1\n")
    put("tum", "zero_quat.txt", "0 0 0 0 0 0 0 0\n")
    put("tum", "seven_fields.txt", "0 0 0 0 0 0 1\n")
    put("tum", "word.txt", "0 0 0 zero 0 0 0 1\n")
    put("tum", "huge.txt", "1e308 1e308 -1e308 1e308 1e-300 0 0 1e300\n")
    put("tum", "crlf.txt", "0 0 0 0 0 0 0 1\r\n1 1 1 1 0 0 0 1\r\n")


def graph_node(points, t, q, node_id=0):
    b = struct.pack("<I", len(points))
    for p in points:
        b += struct.pack("<i3d", 3, *p)
    b += struct.pack("<i3d", 3, *t) + struct.pack("<i4d", 4, *q) + struct.pack("<I", node_id)
    return b


def graph_seeds():
    n1 = graph_node([(1, 0, 0), (0, 1, 0), (0, 0, 1)], (0, 0, 0), (1, 0, 0, 0))
    n2 = graph_node([(2, 0, 0), (0, 2, 0)], (1, 0, 0), (0.7071068, 0, 0, 0.7071068))
    edge = struct.pack("<II", 0, 0) + struct.pack("<i3d", 3, 1, 0, 0) + \
        struct.pack("<i4d", 4, 1, 0, 0, 0) + struct.pack("<d", 1.0)
    two = struct.pack("<I", 2) + n1 + n2 + struct.pack("<I", 1) + edge
    assert len(two) == 372  # as log2graph writes it (GRAPH_FORMAT.md)
    put("graph", "two_nodes.graph", two)
    put("graph", "no_nodes.graph", struct.pack("<II", 0, 0))
    put("graph", "empty.graph", b"")
    put("graph", "truncated.graph", two[:-5])
    put("graph", "huge_nodes.graph", struct.pack("<I", 0xFFFFFFFF) + n1)
    put("graph", "huge_points.graph", struct.pack("<II", 1, 0xFFFFFFFF) + n1[4:])
    put("graph", "nan_pose.graph", struct.pack("<I", 1) +
        graph_node([(1, 0, 0)], (float("nan"), 0, 0), (1, 0, 0, 0)) + struct.pack("<I", 0))
    put("graph", "zero_quat.graph", struct.pack("<I", 1) +
        graph_node([(1, 0, 0)], (0, 0, 0), (0, 0, 0, 0)) + struct.pack("<I", 0))


def bt_seeds():
    head = "# Octomap OcTree binary file\nid OcTree\nsize {n}\nres {r}\ndata\n"
    # .bt: per node 2 bytes, 2 bits per child (00 unknown, 01 occupied leaf, 10 free leaf, 11 inner).
    put("octomap", "one_node.bt", head.format(n=1, r=0.1).encode() + bytes([0b01100001, 0b00000010]))
    put("octomap", "two_levels.bt", head.format(n=2, r=0.05).encode() + bytes([0x03, 0x00, 0x19, 0x00]))
    put("octomap", "empty_tree.bt", head.format(n=0, r=0.1))
    put("octomap", "empty.bt", b"")
    put("octomap", "huge_size.bt", head.format(n=10**18, r=0.1).encode() + b"\xff\xff")
    put("octomap", "nan_res.bt", head.format(n=1, r="nan").encode() + b"\x01\x00")
    put("octomap", "truncated.bt", head.format(n=2, r=0.1).encode() + b"\x03")
    # .ot: per node f32 log-odds and a child-mask byte, then the children.
    ot = "# Octomap OcTree file\nid OcTree\nsize 3\nres 0.1\ndata\n".encode()
    ot += struct.pack("<fB", 0.85, 0b00000011) + struct.pack("<fB", 2.0, 0) + struct.pack("<fB", -1.5, 0)
    put("octomap", "three_nodes.ot", ot)
    put("octomap", "color_tree.ot",
        "# Octomap OcTree file\nid ColorOcTree\nsize 1\nres 0.1\ndata\n".encode() + struct.pack("<fB", 1.0, 0))
    put("octomap", "nan_logodds.ot",
        "# Octomap OcTree file\nid OcTree\nsize 1\nres 0.1\ndata\n".encode() + struct.pack("<fB", float("nan"), 0))


def map_file(blocks, res=0.1, params=(0.7, 0.4, 0.1192, 0.971, 0.5), nknown=None):
    b = b"CSQMIMAP" + struct.pack("<I", 1) + struct.pack("<d", res) + struct.pack("<5d", *params)
    cells = sum(len(v) for _, v in blocks)
    b += struct.pack("<QQ", len(blocks), cells if nknown is None else nknown)
    for key, vals in blocks:
        b += struct.pack("<3i", *key)
        mask = [0] * 8
        for i, _ in vals:
            mask[i // 64] |= 1 << (i % 64)
        b += struct.pack("<8Q", *mask)
        b += b"".join(struct.pack("<f", v) for _, v in sorted(vals))
    return b + struct.pack("<I", zlib.crc32(b) & 0xFFFFFFFF)


def map_seeds():
    put("map_file", "two_blocks.csqmi",
        map_file([((0, 0, 0), [(0, 0.85), (511, -0.4)]), ((-1, 2, -3), [(7, 3.5)])]))
    put("map_file", "empty_map.csqmi", map_file([]))
    put("map_file", "empty.csqmi", b"")
    put("map_file", "magic_only.csqmi", b"CSQMIMAP")
    put("map_file", "bad_crc.csqmi", map_file([((0, 0, 0), [(0, 0.85)])])[:-1] + b"\0")
    put("map_file", "huge_blocks.csqmi", map_file([], nknown=0)[:-20] + struct.pack("<QQ", 2**62, 0))
    put("map_file", "nan_res.csqmi", map_file([], res=float("nan")))
    put("map_file", "key_edge.csqmi", map_file([((2**26, -2**26, 0), [(3, 1.0)])]))


def options_seeds():
    cmds = {
        "map": "map\n--input\ndata/x\n--output\n/tmp/m.csqmi\n--resolution\n0.05\n--max-range\n-1\n"
               "--threads\n2\n--discretize\n--image-up\n-y\n--prob-hit\n0.7",
        "map_bad": "map\n--input\n--output\n/tmp/m.csqmi\n--resolution=-0.1",
        "map_help": "map\n--help",
        "info_beam": "info\nbeam\n--cells\nc.txt\n--sigma\n0.05\n--z-max\n5\n--method\nexact\n--repeat\n3",
        "info_pose": "info\npose\n--map\nm.csqmi\n--pose\n1\n-2\n0.5\n-1.57\n--sensor\nlaser2d_90\n--gamma\n0.2",
        "info_surface": "info\nsurface\n--map\nm.bt\n--out\n/tmp/s\n--height\n1\n--stride\n2\n--scale\n4",
        "plan": "plan\n--map\nm.bt\n--pose\n0\n0\n0\n0\n--robot\naerial\n--policy\nmi\n--out\n/tmp/p\n"
                "--seed\n3\n--threads\n1\n--gamma\n0.1\n--optimistic",
        "explore": "explore\n--world\nw.bt\n--start\n1\n2\n0\n0\n--out\n/tmp/e\n--policy\nfrontier\n"
                   "--max-time\n60\n--seed\n2\n--resolution\n0.1",
        "compare": "compare\n--world\nw.bt\n--out\n/tmp/c\n--policies\ncsqmi,frontier,mi\n--seeds\n2",
        "inline": "plan\n--map=m.bt\n--pose\n1\n2\n--out=x",
        "unknown": "info\nbeam\n--cells\nc\n--sigma\nnan\n--z-max\n1e999\n--bogus",
        "repeat": "map\n--input\na\n--input\nb\n--output\nx",
        "dashdash": "explore\n--\n--world\nw",
    }
    for name, text in cmds.items():
        put("options", name + ".txt", text)


def plan_config_seeds():
    put("plan_config", "full.json", """{
  "robot": {"kind": "aerial", "body": {"shape": "cylinder", "radius_m": 0.3, "height_m": 0.2},
            "mount": {"position_m": [0.1, 0, 0.2], "pitch_deg": -10, "yaw_deg": 0},
            "limits": {"speed_mps": 1.0, "yaw_rate_degps": 90, "climb_rate_mps": 0.5},
            "min_altitude_m": 0.5, "max_altitude_m": 2.5},
  "sensor": {"preset": "rgbd", "sigma_m": 0.05, "z_min_m": 0.1, "z_max_m": 4.0},
  "policy": "csqmi", "gamma": 0.1,
  "box": {"min": [-5, -5, 0], "max": [5, 5, 3]},
  "actions": {"sensing_spacing_m": 3, "sensing_turn_deg": 50, "max_candidates": 20,
              "simplify_top": 5, "blacklist_after_failures": 3, "blacklist_radius_m": 0.5},
  "collision": {"unknown_is_obstacle": true},
  "frontiers": {"cluster_radius_m": 0.4, "min_cluster_cells": 3, "limit_to_sensing": true},
  "view_poses": {"min_distance_m": 0.5, "max_distance_m": 3, "samples_per_cluster": 50,
                 "poses_per_cluster": 3},
  "roadmap": {"initial_samples": 500, "samples_per_step": 100, "k_neighbors": 10,
              "max_edge_length_m": 2},
  "seed": 7, "threads": 1
}
""")
    put("plan_config", "empty_object.json", "{}")
    put("plan_config", "empty.json", "")
    put("plan_config", "not_object.json", "[1, 2, 3]")
    put("plan_config", "wrong_type.json", '{"gamma": "0.1"}')
    put("plan_config", "unknown_key.json", '{"robot": {"speed": 1}}')
    put("plan_config", "huge.json", '{"gamma": 1e308, "seed": 18446744073709551615, "threads": 99999999}')
    put("plan_config", "negative.json", '{"actions": {"max_candidates": -1}}')
    put("plan_config", "ground.json", '{"robot": {"kind": "ground", "body": {"shape": "box"}}, "policy": "frontier"}')


def world_seeds():
    # First byte: 0 .bt, 1 .ot, 2 .pcd, 3 .stl, 4 .ply, 5 .obj.
    d = os.path.join(ROOT, "octomap")
    with open(os.path.join(d, "seed_two_levels.bt"), "rb") as f:
        put("world", "two_levels_bt", b"\x00" + f.read())
    with open(os.path.join(d, "seed_three_nodes.ot"), "rb") as f:
        put("world", "three_nodes_ot", b"\x01" + f.read())
    pts = [(0, 0, 0), (0.3, 0, 0), (0, 0.3, 0.2)]
    h = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, 3, "ascii")
    put("world", "voxels_pcd", b"\x02" + (h + "".join(f"{x} {y} {z}\n" for x, y, z in pts)).encode())
    tri = (0, 0, 0), (1, 0, 0), (0, 1, 0.5)
    stl = "solid t\nfacet normal 0 0 1\nouter loop\n" + "".join(
        f"vertex {x} {y} {z}\n" for x, y, z in tri) + "endloop\nendfacet\nendsolid t\n"
    put("world", "ascii_stl", b"\x03" + stl.encode())
    bstl = b"\0" * 80 + struct.pack("<I", 1) + struct.pack("<12f", 0, 0, 1, *sum(tri, ())) + b"\0\0"
    put("world", "binary_stl", b"\x03" + bstl)
    ply = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
           "0 0 0\n1 0 0\n1 1 0\n0 1 0.5\n4 0 1 2 3\n")
    put("world", "quad_ply", b"\x04" + ply.encode())
    obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 1\nf 1 2 3\nf 1 3 4\n"
    put("world", "two_tris_obj", b"\x05" + obj.encode())
    put("world", "bad_index_obj", b"\x05" + b"v 0 0 0\nf 1 2 3\n")
    put("world", "bad_index_ply", b"\x04" + ply.replace("4 0 1 2 3", "4 0 1 2 99").encode())
    put("world", "huge_stl", b"\x03" + b"\0" * 80 + struct.pack("<I", 0xFFFFFFFF) + b"\0" * 50)


def bundled_seeds():
    """A few bundled data files, as they are (real layouts the fuzzer mutates from)."""
    for target, rel in [("pcd", "fixtures/pcl/bunny.pcd"),
                        ("pcd", "sequences/slambook2_living_room/pcd_stride2/1.pcd"),
                        ("graph", "fixtures/octomap/spherical_scan.graph"),
                        ("octomap", "worlds/geb079.bt")]:
        with open(os.path.join(DATA, rel), "rb") as f:
            put(target, "data_" + os.path.basename(rel), f.read())


if __name__ == "__main__":
    bundled_seeds()
    pcd_seeds()
    tum_seeds()
    graph_seeds()
    bt_seeds()
    map_seeds()
    options_seeds()
    plan_config_seeds()
    world_seeds()
