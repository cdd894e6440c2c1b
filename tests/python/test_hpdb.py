"""The Python database reader/writer against the C library, both ways:
identical bytes for the same content, each reads what the other wrote, the
same verdict on damaged files; and a database embedded into a program."""
import subprocess
import ctypes as C
import zlib
from pathlib import Path

import numpy as np
import pytest

from db_tools import hpdb
from db_tools import libhandpose as hp

RNG = np.random.default_rng(3)
ROOT = Path(__file__).resolve().parents[2]


def random_silhouette():
    yy, xx = np.mgrid[0:64, 0:64]
    img = np.zeros((64, 64), bool)
    for _ in range(RNG.integers(1, 5)):
        cx, cy, r = RNG.integers(0, 64, 2).tolist() + [int(RNG.integers(2, 14))]
        img |= (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
    return img


def random_content(n):
    sil, rid, hl = [], [], []
    for _ in range(n):
        f = hp.features_of_silhouette(random_silhouette())
        sil.append(hp.bitmap_words(f.silhouette))
        rid.append(hp.bitmap_words(f.ridge))
        hl.append(np.frombuffer(bytes(f.hlac), dtype=np.uint8))
    joints = RNG.integers(-3000, 11000, (n, 20)).astype(np.int16)
    return np.array(sil), np.array(rid), np.array(hl), joints


@pytest.fixture(scope="module")
def content():
    return random_content(25)


HEADERS = [
    {},
    {"description": "shapes: S M L; mounts: nominal, +3 mm x", "build_id": bytes(range(16)),
     "norm_mode": 1, "fixed_rect": (10, -4, 600, 400), "c_q16": 20000, "c3_q8": 1000, "frame_width": 640},
    {"part_blocks": (0x0f0f, 0xf0f0 << 16, 1 << 63, 0xff << 40, 0x3c)},
]


def test_part_table_is_read_back_and_checked(content):
    parts = (0x0f0f, 0xf0f0 << 16, 1 << 63, 0xff << 40, 0x3c)
    data = hpdb.to_bytes(hpdb.Header(part_blocks=parts), *content)
    assert hpdb.read(data)[0].part_blocks == parts
    db = hp.Database(data)
    assert db.db.header.flags == hpdb.FLAG_PARTS and tuple(db.db.header.part_blocks) == parts
    assert hpdb.read(hpdb.to_bytes(hpdb.Header(), *content))[0].part_blocks == ()
    with pytest.raises(ValueError):
        hpdb.to_bytes(hpdb.Header(part_blocks=(1, 2, 0, 4, 5)), *content)  # an empty region
    # a flag without its table, and a table without its flag: both sides refuse
    for flag, part in ((1, 0), (0, 1)):
        b = bytearray(hpdb.to_bytes(hpdb.Header(part_blocks=parts), *content))
        b[40:44] = flag.to_bytes(4, "little")
        b[hpdb.OFF["parts"] + 16:hpdb.OFF["parts"] + 24] = part.to_bytes(8, "little")
        b[16:20] = bytes(4)
        b[16:20] = zlib.crc32(bytes(b[:hpdb.HEADER_SIZE])).to_bytes(4, "little")
        assert hp.db_open_status(bytes(b)) == -12
        assert python_verdict(bytes(b)) == "HP_ERR_DB_CORRUPT"


@pytest.mark.parametrize("fields", HEADERS)
def test_python_writes_the_bytes_c_writes(content, fields):
    h = hpdb.Header(entry_count=len(content[0]))
    for k, v in fields.items():
        setattr(h, k, v)
    py = hpdb.to_bytes(h, *content)
    c = hp.db_write_c(fields, *content)
    assert py == c
    assert hp.db_open_status(py) == hp.HP_OK


def test_weights_agree_and_are_checked(content):
    w = RNG.integers(1, 65536, len(content[0])).astype(np.uint16)
    py = hpdb.to_bytes(hpdb.Header(), *content, weights=w)
    assert py == hp.db_write_c({}, *content, weights=w)
    assert np.array_equal(hpdb.read(py)[1]["weights"], w)
    assert (hpdb.read(hpdb.to_bytes(hpdb.Header(), *content))[1]["weights"] == 1).all()
    db = hp.Database(py)
    assert np.ctypeslib.as_array(C.cast(db.db.weights, C.POINTER(C.c_uint16)), (len(w),)).tolist() == w.tolist()
    with pytest.raises(ValueError):
        hpdb.to_bytes(hpdb.Header(), *content, weights=np.zeros(len(w)))
    with pytest.raises(hp.HandposeError):
        hp.db_write_c({}, *content, weights=np.zeros(len(w)))
    # a zero weight written behind the writers' backs (checksums fixed): both refuse it
    b = bytearray(py)
    off = int(np.frombuffer(py[128 + 16 * 11:136 + 16 * 11], "<u8")[0])
    b[off:off + 2] = bytes(2)
    b[20:24] = zlib.crc32(bytes(b[hpdb.HEADER_SIZE:])).to_bytes(4, "little")
    b[16:20] = hpdb._header_crc(bytes(b[:hpdb.HEADER_SIZE])).to_bytes(4, "little")
    assert hp.db_open_status(bytes(b)) == -12 and python_verdict(bytes(b)) == "HP_ERR_DB_CORRUPT"


def test_empty_database_bytes_agree():
    empty = (np.zeros((0, 64), np.uint64), np.zeros((0, 64), np.uint64), np.zeros((0, 1600), np.uint8),
             np.zeros((0, 20), np.int16))
    assert hpdb.to_bytes(hpdb.Header(), *empty) == hp.db_write_c({}, *empty)


def test_each_reads_what_the_other_wrote(content, tmp_path):
    c_bytes = hp.db_write_c({"description": "from C"}, *content)
    h, sec = hpdb.read(c_bytes)
    assert h.entry_count == 25 and h.description == "from C" and h.c1_q24 == 33554
    assert np.array_equal(sec["silhouettes"], content[0])
    assert np.array_equal(sec["ridges"], content[1])
    assert np.array_equal(sec["hlac"], content[2])
    assert np.array_equal(sec["joints"], content[3])
    assert np.array_equal(sec["area"], np.bitwise_count(content[1]).sum(axis=1))
    path = tmp_path / "py.hpdb"
    hpdb.write(path, hpdb.Header(description="from Python"), *content)
    db = hp.Database.from_file(path)
    assert db.db.count == 25
    assert db.db.header.description == b"from Python"
    assert [bytes(n.value).decode() for n in db.db.header.joint_names] == hpdb.JOINTS
    h2, _ = hpdb.read(path)  # memory-mapped
    assert h2.file_size == path.stat().st_size


def test_search_from_python_equals_reference(content):
    db = hp.Database(hpdb.to_bytes(hpdb.Header(), *content))
    for _ in range(30):
        q = hp.features_of_silhouette(random_silhouette())
        st, fast = db.search(q, seed=int(RNG.integers(-1, 25)))
        st2, ref = db.search(q, exhaustive=True)
        assert st == st2
        assert (fast.index, fast.e_q8, fast.runner_up, fast.runner_up_e_q8) == \
               (ref.index, ref.e_q8, ref.runner_up, ref.runner_up_e_q8)


C_CODE = {hp.HP_OK: None, -11: "HP_ERR_DB_TRUNCATED", -12: "HP_ERR_DB_CORRUPT", -13: "HP_ERR_DB_CRC",
          -9: "HP_ERR_DB_MAGIC", -10: "HP_ERR_DB_VERSION"}


def python_verdict(data):
    try:
        hpdb.read(data)
        return None
    except hpdb.DatabaseError as e:
        return e.code


def test_same_verdict_on_damaged_files(content):
    good = hpdb.to_bytes(hpdb.Header(), *content)
    for i in range(400):
        b = bytearray(good)
        kind = i % 4
        if kind == 0:
            b = b[:int(RNG.integers(0, len(b)))]
        else:
            for _ in range(1 + i % 3):
                b[int(RNG.integers(0, len(b)))] ^= 1 << int(RNG.integers(0, 8))
        if kind == 3:  # make the checksums right again: the field checks must speak
            b[20:24] = zlib.crc32(bytes(b[hpdb.HEADER_SIZE:])).to_bytes(4, "little")
            b[16:20] = hpdb._header_crc(bytes(b[:hpdb.HEADER_SIZE])).to_bytes(4, "little")
        assert C_CODE[hp.db_open_status(bytes(b))] == python_verdict(bytes(b)), i


def test_same_verdict_on_edited_header_fields(content):
    """Every header byte set to random values, header checksum made right."""
    good = hpdb.to_bytes(hpdb.Header(description="abc"), *content)
    for pos in list(range(0, 400)) + list(range(860, 900)) + list(range(1880, 2048, 3)):
        if 16 <= pos < 20:
            continue
        b = bytearray(good)
        b[pos] = (b[pos] + int(RNG.integers(1, 256))) % 256
        b[16:20] = hpdb._header_crc(bytes(b[:hpdb.HEADER_SIZE])).to_bytes(4, "little")
        assert C_CODE[hp.db_open_status(bytes(b))] == python_verdict(bytes(b)), pos


def test_embedded_database_links_and_opens(content, tmp_path):
    db_path = tmp_path / "tiny.hpdb"
    hpdb.write(db_path, hpdb.Header(description="embedded"), *content)
    (tmp_path / "db.S").write_text(hpdb.embed_asm(db_path))
    (tmp_path / "db.h").write_text(hpdb.embed_header())
    (tmp_path / "db_c.c").write_text(hpdb.embed_c(db_path, "hp_db_array"))
    (tmp_path / "main.c").write_text(
        '#include <stdio.h>\n#include "handpose.h"\n#include "db.h"\n'
        "extern const uint8_t *const hp_db_array; extern const size_t hp_db_array_size;\n"
        "int main(void) { hp_db a, b;\n"
        "  int s1 = hp_db_open(&a, hp_embedded_db, HP_EMBEDDED_DB_SIZE, 0);\n"
        "  int s2 = hp_db_open(&b, hp_db_array, hp_db_array_size, 0);\n"
        '  printf("%d %d %u %s\\n", s1, s2, a.count, b.header.description); return s1 || s2; }\n')
    exe = tmp_path / "embedded"
    subprocess.run(["gcc", "-std=c99", "-I", str(ROOT / "lib"), "-I", str(tmp_path), str(tmp_path / "main.c"),
                    str(tmp_path / "db.S"), str(tmp_path / "db_c.c"), str(ROOT / "build" / "libhandpose.a"),
                    "-lm", "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["0", "0", "25", "embedded"]


FISHEYE = ("fisheye", 458.4, 458.9, 361.25, 238.5, (0.012, -0.003, 0.0007, -0.0004, 0.0))


def test_camera_and_mount_round_trip_both_ways(content):
    """Format 3 records the camera and mount a database was rendered for:
    the same bytes from both writers, read back by both readers."""
    fields = {"camera": FISHEYE, "mount": (1.5, -6.25, 0.75)}
    py = hpdb.to_bytes(hpdb.Header(**fields), *content)
    assert py == hp.db_write_c(fields, *content)
    h, _ = hpdb.read(py)
    assert h.camera == FISHEYE and h.mount == (1.5, -6.25, 0.75)
    c = hp.Database(py).db.header
    assert (c.camera.model, c.camera.width, c.camera.fx, c.camera.cy, c.camera.k[1]) == (1, 720, 458.4, 238.5, -0.003)
    assert (c.mount.yaw, c.mount.pitch, c.mount.roll) == (1.5, -6.25, 0.75)
    # without one: the spec's pinhole at the frame size
    assert hpdb.read(hpdb.to_bytes(hpdb.Header(), *content))[0].camera == \
        ("pinhole", 360.0, 360.0, 359.5, 239.5, (0.0,) * 5)


def test_format_2_reads_as_the_spec_camera(content):
    b = bytearray(hpdb.to_bytes(hpdb.Header(camera=FISHEYE), *content))
    b[8:12] = (2).to_bytes(4, "little")
    b[hpdb.OFF["camera"]:hpdb.OFF["end"]] = bytes(hpdb.OFF["end"] - hpdb.OFF["camera"])
    b[16:20] = hpdb._header_crc(bytes(b[:hpdb.HEADER_SIZE])).to_bytes(4, "little")
    h, _ = hpdb.read(bytes(b))
    assert h.camera is None and h.camera_or_spec()[1:5] == (360.0, 360.0, 359.5, 239.5)
    c = hp.Database(bytes(b)).db.header
    assert (c.version, c.camera.model, c.camera.fx, c.camera.cx) == (2, 0, 360.0, 359.5)


def test_same_verdict_on_edited_camera_fields(content):
    """Random values in the camera and mount fields (a double's every
    byte, NaN and infinities among them), header checksum made right:
    both readers accept or refuse alike."""
    good = hpdb.to_bytes(hpdb.Header(camera=FISHEYE, mount=(1.0, 2.0, 3.0)), *content)
    specials = [np.nan, np.inf, -1.0, 0.0, 1e7, 2e3, 95.0, 185.0]
    refused = 0
    for i in range(600):
        b = bytearray(good)
        if i % 2:
            pos = int(RNG.integers(hpdb.OFF["camera"], hpdb.OFF["end"]))
            b[pos] = int(RNG.integers(0, 256))
        else:
            slot = int(RNG.integers(0, 12))
            o = hpdb.OFF["cam_doubles"] + 8 * slot
            b[o:o + 8] = np.array([specials[i // 2 % len(specials)]], "<f8").tobytes()
        b[16:20] = hpdb._header_crc(bytes(b[:hpdb.HEADER_SIZE])).to_bytes(4, "little")
        v = python_verdict(bytes(b))
        assert C_CODE[hp.db_open_status(bytes(b))] == v, i
        refused += v is not None
    assert 50 < refused < 550  # both outcomes were tried


def test_stream_writer_gives_write_s_bytes(content, tmp_path):
    # the builder's writer: entries in ranges, in any order, the joints and
    # weights at the end; the same file as write(), and nothing left behind
    sil, rid, hl, jt = content
    n = len(sil)
    wt = RNG.integers(1, 9, n).astype(np.uint16)
    for fields in HEADERS:
        h = hpdb.Header(entry_count=n, **fields)
        want = hpdb.to_bytes(h, sil, rid, hl, jt, wt)
        w = hpdb.StreamWriter(tmp_path / "s.hpdb", n, h.c1_q24, h.c2_q24)
        for k0 in (20, 7, 0, 13):  # ranges [20, 25), [7, 13), [0, 7), [13, 20)
            k1 = {20: n, 7: 13, 0: 7, 13: 20}[k0]
            w.put(k0, sil[k0:k1], rid[k0:k1], hl[k0:k1])
        w.finish(h, jt, wt)
        assert (tmp_path / "s.hpdb").read_bytes() == want
        assert sorted(p.name for p in tmp_path.iterdir()) == ["s.hpdb"]
    w = hpdb.StreamWriter(tmp_path / "t.hpdb", n, h.c1_q24, h.c2_q24)
    with pytest.raises(ValueError):
        w.put(n - 1, sil[:2], rid[:2], hl[:2])  # past the last entry
    with pytest.raises(ValueError):
        w.finish(hpdb.Header(c1_q24=h.c1_q24 + 1), jt, wt)  # other constants than th2 was written with
    w.abort()
    assert not (tmp_path / "t.hpdb").exists() and not (tmp_path / "t.hpdb.tmp").exists()


def some_robots(n):
    a = hpdb.Robot("hand_a", ["j0", "j1", "wrist"], [-3000, -100, -4500], [9000, 9000, 4500], [0, 4, hpdb.WHOLE_HAND],
                   np.stack([RNG.integers(-3000, 9000, n), RNG.integers(-100, 9000, n),
                             RNG.integers(-4500, 4500, n)], axis=1).astype(np.int16), "test: three joints")
    b = hpdb.Robot("hand_b", [f"b{j}" for j in range(16)], [-1000] * 16, [1000] * 16, [j // 4 for j in range(16)],
                   RNG.integers(-1000, 1000, (n, 16)).astype(np.int16))
    return [a, b]


def test_robots_round_trip_and_the_library_finds_them(content):
    robots = some_robots(25)
    data = hpdb.to_bytes(hpdb.Header(), *content, robots=robots)
    h, sec = hpdb.read(data)
    assert h.robot_count == 2 and h.robots_offset == hpdb.layout(25)[1]
    for got, want in zip(sec["robots"], robots):
        assert (got.name, got.joint_names, got.lower_cdeg, got.upper_cdeg, got.parts, got.description) == \
               (want.name, want.joint_names, want.lower_cdeg, want.upper_cdeg, want.parts, want.description)
        assert np.array_equal(got.values, want.values)
    db = hp.Database(data)
    assert db.db.header.robot_count == 2
    assert (db.find_robot("hand_a"), db.find_robot("hand_b")) == (0, 1)
    with pytest.raises(hp.HandposeError):
        db.find_robot("hand_c")
    # the blend from Python: a robot joint of the whole hand, in range
    est = hp.PoseEstimator(db, robot=0)
    st, pose = est(hp.features_of_silhouette(random_silhouette()))
    assert st == hp.HP_OK and pose.robot_joints == 3 and -4500 <= pose.robot_cdeg[2] <= 4500


def test_set_robots_keeps_the_entries(content, tmp_path):
    path = tmp_path / "r.hpdb"
    hpdb.write(path, hpdb.Header(description="x"), *content)
    plain = path.read_bytes()
    robots = some_robots(25)
    hpdb.set_robots(path, robots)
    both = path.read_bytes()
    assert both == hpdb.to_bytes(hpdb.Header(description="x"), *content, robots=robots)
    n_entries = hpdb.layout(25)[1]
    assert both[hpdb.HEADER_SIZE:n_entries] == plain[hpdb.HEADER_SIZE:n_entries]
    hpdb.set_robots(path, robots[1:])  # replaced, not added
    assert path.read_bytes() == hpdb.to_bytes(hpdb.Header(description="x"), *content, robots=robots[1:])
    hpdb.set_robots(path, [])
    assert path.read_bytes() == plain
    # a format-3 file (no robot fields, no edge-region area) reads, and
    # becomes format 5 with its robots (its features made with the area of
    # every earlier database)
    b = bytearray(plain)
    b[8] = 3
    b[1992:1996] = bytes(4)
    b[16:20] = hpdb._header_crc(bytes(b[:hpdb.HEADER_SIZE])).to_bytes(4, "little")
    path.write_bytes(bytes(b))
    assert hpdb.read(path)[0].version == 3 and hp.db_open_status(bytes(b)) == hp.HP_OK
    hpdb.set_robots(path, robots)
    assert path.read_bytes() == both
    assert not list(tmp_path.glob("*.tmp"))


def test_robots_are_checked_before_writing(content):
    a = some_robots(25)[0]
    for change in (dict(name=""), dict(name="x" * 32), dict(joint_names=["j0", "j0", "w"]),
                   dict(parts=[0, 5, 1]), dict(lower_cdeg=[9001, -100, -4500]),
                   dict(values=a.values[:3]), dict(values=a.values + 10000), dict(description="d" * 256)):
        r = hpdb.Robot(**{**a.__dict__, **change})
        with pytest.raises(ValueError):
            hpdb.to_bytes(hpdb.Header(), *content, robots=[r])
    with pytest.raises(ValueError):
        hpdb.to_bytes(hpdb.Header(), *content, robots=[a, a])  # the same name twice


def test_same_verdict_on_damaged_robot_sections(content):
    good = hpdb.to_bytes(hpdb.Header(), *content, robots=some_robots(25))
    base = hpdb.layout(25)[1]
    for i in range(600):
        b = bytearray(good)
        if i % 5 == 0:
            b = b[:int(RNG.integers(base, len(b)))]
        else:
            for _ in range(1 + i % 3):
                pos = int(RNG.integers(base, len(b))) if i % 7 else 360 + int(RNG.integers(0, 24))
                b[pos] ^= 1 << int(RNG.integers(0, 8))
            if i % 2:  # checksums right again: the section checks must speak
                b[20:24] = zlib.crc32(bytes(b[hpdb.HEADER_SIZE:])).to_bytes(4, "little")
                b[16:20] = hpdb._header_crc(bytes(b[:hpdb.HEADER_SIZE])).to_bytes(4, "little")
        assert C_CODE[hp.db_open_status(bytes(b))] == python_verdict(bytes(b)), i


def test_extractor_takes_the_databases_settings():
    # hp_params_for_db through ctypes: the header's normalization, fixed
    # rectangle and edge-region area, nothing copied by the caller; and
    # hp_params_check_db's sentence for settings that contradict them
    h = hpdb.Header(norm_mode=hpdb.NORM["square"], fixed_rect=(0, 0, 0, 0), edge_min_area=250)
    ext = hp.Extractor.for_db(720, 480, h)
    assert (ext.params.norm, ext.params.edge_min_area) == (hpdb.NORM["square"], 250)
    c = hp.DbHeader()
    c.norm_mode, c.edge_min_area = hpdb.NORM["fixed"], 1000
    assert hp.Extractor.for_db(720, 480, c).check_db(c) is None
    assert ext.check_db(c) == "edge_min_area: the settings' 250 pixels, the database's 1000"
