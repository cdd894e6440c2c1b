"""The database builder: poses x hand shapes x camera mounts, rendered,
their features computed by the C library exactly as a camera frame's would
be (the silhouette goes through binarization, labeling and the downscale
too), written with db_tools.hpdb. Parallel over all cores; the same seed
gives the same bytes; the file appears only when complete.
"""
import dataclasses
import hashlib
import os
import sys
import time
from multiprocessing import Pool

import numpy as np

from . import hand_model as hm
from . import hpdb
from . import libhandpose as hp
from . import mesh_hand, spec
from . import poses as ps
from . import render as rd


FAMILIES = ("capsule", "mesh", "mix")  # what a database's hands can be built of (docs/accuracy.md, "Hand families")


def shapes(n, seed=11, family="capsule"):
    """n hand shapes from small to large adults (overall scale 0.88..1.12)
    with per-bone variation of a few percent: capsule hands
    (hand_model.HandShape), skinned mesh hands (mesh_hand.MeshShape, each
    with its own proportions) or, for "mix", n of each."""
    if family == "mix":
        return shapes(n, seed, "capsule") + shapes(n, seed, "mesh")
    if family == "mesh":
        rng = np.random.default_rng(seed)
        return [mesh_hand.sample(rng, f"mesh{k}", size) for k, size in
                enumerate(np.linspace(0.88, 1.12, n) if n > 1 else [1.0])]
    if family != "capsule":
        raise ValueError(f"no hand family {family!r} (one of {', '.join(FAMILIES)})")
    rng = np.random.default_rng(seed)
    out = []
    for k, scale in enumerate(np.linspace(0.88, 1.12, n) if n > 1 else [1.0]):
        s = hm.HandShape(f"shape{k}", scale * (1 + rng.normal(0, 0.03, (5, 3))),
                         scale * (1 + rng.normal(0, 0.04, 5)), scale * (1 + rng.normal(0, 0.03)),
                         scale * (1 + rng.normal(0, 0.02)))
        out.append(s)
    return out


# The calibration's atlas: flat hands of more shapes than the database's
# poses are rendered with, from small to large adults and of other
# proportions, so that an operator's flat hand finds one like it whatever
# the hand (docs/calibration.md). Families without: none.
ATLAS_SIZES = (0.85, 0.92, 1.0, 1.08, 1.15)
ATLAS_DRAWS = 2
# Each calibration hand's flat view at the nominal mount and with the
# camera moved by the spec's "few millimetres" along each axis of H
# (mm): the fit fits a rotation, and a camera off by a few mm would
# otherwise be read as turned (docs/calibration.md, "Offsets").
ATLAS_OFFSETS_MM = ((0, 0, 0), (3, 0, 0), (-3, 0, 0), (0, 3, 0), (0, -3, 0), (0, 0, 3), (0, 0, -3))
# The flat-hand views hp_calibrate_fit reads at most (lib/handpose.h,
# HP_CALIBRATE_MAX_VIEWS): a build with more refuses, since the fit would
# never see the last ones.
MAX_CALIBRATION_VIEWS = 512


def calibration_views(hands):
    """The calibration views of a database of these hands (its shapes,
    then its atlas's), in entry order: [(hand, render.Mount offset)], each
    hand's flat hand at every ATLAS_OFFSETS_MM."""
    return [(s, rd.Mount(f"offset{k}", *o)) for s in hands for k, o in enumerate(ATLAS_OFFSETS_MM)]


def calibration_hands(n_shapes, family):
    """The hand of each calibration view of a database built with these
    n_shapes and family, in entry order: a profile's [fit] hand_entry
    indexes it."""
    return [h for h, _ in calibration_views(shapes(n_shapes, family=family) + atlas_shapes(family))]


def atlas_shapes(family, seed=13):
    """The atlas's hands for a database of this family: ATLAS_DRAWS
    proportion draws at each of ATLAS_SIZES, per family ('mix': both)."""
    if family == "mix":
        return atlas_shapes("capsule", seed) + atlas_shapes("mesh", seed)
    rng = np.random.default_rng(seed)
    out = []
    for d in range(ATLAS_DRAWS):
        for size in ATLAS_SIZES:
            if family == "mesh":
                out.append(mesh_hand.sample(rng, f"atlas-mesh{len(out)}", size))
            else:
                out.append(hm.HandShape(f"atlas{len(out)}", size * (1 + rng.normal(0, 0.04, (5, 3))),
                                        size * (1 + rng.normal(0, 0.08, 5)), size * (1 + rng.normal(0, 0.04)),
                                        size * (1 + rng.normal(0, 0.03))))
    return out


def scaled(shape, f, name):
    """The same hand f times as large (every length and thickness)."""
    import copy
    out = copy.deepcopy(shape)
    out.name = name
    if rd.family(shape) == "capsule":
        out.length, out.radius = shape.length * f, shape.radius * f
        out.palm_width, out.palm_length = shape.palm_width * f, shape.palm_length * f
    else:
        out.scale = shape.scale * f
    return out


PERSONAL_SIZES = (0.96, 1.0, 1.04)  # the fitted hand and its neighbours: the size the fit tells least


def fitted_hand(fit, n_shapes, family, database_id):
    """The hand hp_calibrate matched (a profile's [fit] hand_entry) among
    the calibration hands of a database built with these n_shapes and
    family, whose build id is database_id; ValueError when the profile was
    fitted against another database or names no such hand; None when the
    fit matched none (hand_entry -1). The calibration views are the
    database's first entries (calibration_views; build() refuses to merge
    two of them)."""
    hands = calibration_hands(n_shapes, family)
    entry = int(fit.get("hand_entry", -1))
    if entry == -1:
        return None
    if fit.get("database", database_id.hex()) != database_id.hex():
        raise ValueError(f"the profile was fitted against another database (build id {fit['database']}, this "
                         f"build's default {database_id.hex()}): its hand_entry names that one's hand; build with "
                         "the --family, --shapes, --entries and --seed of that database")
    if not 0 <= entry < len(hands):
        raise ValueError(f"the profile's hand_entry {entry} is none of this database's {len(hands)} calibration views")
    return hands[entry]


def mounts(n, seed=12):
    """The nominal mount and n - 1 offsets of a few mm and degrees."""
    rng = np.random.default_rng(seed)
    out = [rd.Mount()]
    for k in range(1, n):
        out.append(rd.Mount(f"mount{k}", *rng.uniform(-4, 4, 3), *rng.uniform(-4, 4, 3)))
    return out


_EXTRACTOR: dict = {}


def features_of_silhouette_frame(sil, norm="fixed", rect=(0, 0, 0, 0)):
    """Features of a rendered silhouette, through the whole library chain
    (fixed threshold on a grey frame: the same labeling and downscale as a
    camera frame)."""
    key = (sil.shape, norm, tuple(rect))
    if key not in _EXTRACTOR:
        _EXTRACTOR[key] = hp.Extractor(sil.shape[1], sil.shape[0], method="fixed", threshold=127, norm=norm,
                                       fixed_rect=tuple(rect))
    return _EXTRACTOR[key](sil.astype(np.uint8) * 255, "grey")


def turned(mount, correction):
    """mount with a profile's correction (yaw, pitch, roll deg) added, as
    the renderer composes a mount's angles (render.Mount)."""
    yaw, pitch, roll = correction
    return rd.Mount(mount.name, mount.dx, mount.dy, mount.dz, mount.pitch + pitch, mount.yaw + yaw,
                    mount.roll + roll)


def _work(task):
    pose, shape, mount, norm, rect, model = task
    if rd.family(shape) == "capsule":
        caps = hm.capsules(pose, shape)  # once, for the check and the rendering
        if hm.fingers_intersect(pose, shape, caps=caps[0]):
            return None
    else:  # a pose is plausible as the default capsule hand finds it (the same poses for every family)
        caps = None
        if hm.fingers_intersect(pose, None):
            return None
    sil = rd.render_silhouette(pose, shape, rd.Camera(mount, model=model), caps=caps)
    st, f = features_of_silhouette_frame(sil, norm, rect)
    return (hp.bitmap_words(f.silhouette), hp.bitmap_words(f.ridge),
            np.frombuffer(bytes(f.hlac), dtype=np.uint8).copy(), st)


def _part_hits(task):
    """Where each part, rendered alone, falls in the silhouette of one pose."""
    pose, shape, mount, rect, model = task
    cam = rd.Camera(mount, model=model)
    out = np.zeros((len(rd.PARTS), 64, 64))
    for p, part in enumerate(rd.PARTS):
        st, f = features_of_silhouette_frame(rd.render_silhouette(pose, shape, cam, part), "fixed", rect)
        if st == hp.HP_OK:
            out[p] = hp.from_bitmap(f.silhouette)
    return out


def part_regions(poses, shp, mnt, norm="fixed", rect=(0, 0, 0, 0), samples=600, share=0.02, model=None):
    """The database's part table: for each part (thumb, index..little), the
    8x8 blocks of the 64x64 silhouette where that part, rendered alone, is
    seen in at least `share` of `samples` of the database's poses (spread
    over its shapes and mounts). A camera fixed to the hand sees each part
    in a region of its own; only the fixed normalization keeps it there, so
    other modes get no table (())."""
    if norm != "fixed" or not len(poses):
        return ()
    pick = np.linspace(0, len(poses) - 1, min(samples, len(poses))).astype(int)
    tasks = [(poses[i], shp[n % len(shp)], mnt[(n // len(shp)) % len(mnt)], rect, model) for n, i in enumerate(pick)]
    hits = np.zeros((len(rd.PARTS), 64, 64))
    with Pool(min(os.cpu_count() or 1, len(tasks))) as pool:  # counts add up the same in any order
        for h in pool.imap_unordered(_part_hits, tasks, chunksize=16):
            hits += h
    seen = hits > share * len(pick)
    blocks = seen.reshape(len(rd.PARTS), 8, 8, 8, 8).any(axis=(2, 4)).reshape(len(rd.PARTS), 64)
    masks = tuple(sum(1 << int(b) for b in np.nonzero(m)[0]) for m in blocks)  # Python ints: block 63 is bit 63
    return masks if all(masks) else ()


class Views:
    """Distinct views and the poses merged into each: add() a rendered
    pose's features; one equal to an earlier view's (silhouette, ridge and
    HLAC) joins it and returns False. A new view's features go to `sink`
    (sink(k0, silhouettes, ridges, hlac) for views k0.., in batches of
    `batch`: hpdb.StreamWriter.put) and are not kept here; what is kept is
    an index by a 128-bit digest and each view's pose sum and count, about
    300 bytes a view. flush() hands over the last batch."""

    def __init__(self, capacity, sink=None, batch=1024):
        self.pose_sum = np.zeros((capacity, 20))
        self.count = np.zeros(capacity, np.int64)
        self.index, self.n, self.added = {}, 0, 0
        self.sink, self.batch, self.pending, self.first = sink, batch, [], 0

    def add(self, sil, rid, hlac, pose):
        # the digest, not the view's 2.6 KB: the index of a million-entry
        # build in about 100 MB (two different views colliding: about 1e-27)
        key = hashlib.blake2b(sil.tobytes() + rid.tobytes() + hlac.tobytes(), digest_size=16).digest()
        k = self.index.setdefault(key, self.n)
        self.pose_sum[k] += pose
        self.count[k] += 1
        self.added += 1
        if k < self.n:
            return False
        self.n += 1
        self.pending.append((sil, rid, hlac))
        if len(self.pending) >= self.batch:
            self.flush()
        return True

    def flush(self):
        if self.pending and self.sink is not None:
            self.sink(self.first, *(np.stack(x) for x in zip(*self.pending)))
        self.first += len(self.pending)
        self.pending = []

    def poses(self):
        """(n, 20): the mean pose of each view."""
        return self.pose_sum[:self.n] / self.count[:self.n, None]


class Progress:
    """A progress line on stderr: rewritten in place (\\r) on a terminal;
    otherwise one newline-terminated line every tenth of the work, so that a
    log reads line by line. The ETA is the rate since the first report (the
    workers' start-up is not work)."""

    def __init__(self, total, what="build", stream=None):
        self.total, self.what = total, what
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.t0 = time.time()
        self.first = None  # (time, done) of the first report
        self.last_tenth = 0

    def __call__(self, done):
        now = time.time()
        if self.first is None:
            self.first = (now, done)
        t1, d1 = self.first
        eta = (now - t1) / (done - d1) * (self.total - done) if done > d1 else None
        line = (f"{self.what}: {done}/{self.total} ({100 * done // max(self.total, 1)}%) {now - self.t0:6.1f} s"
                + (f", ETA {int(eta) // 60}m{int(eta) % 60:02d}s" if eta is not None and done < self.total else ""))
        if self.tty:
            self.stream.write("\r" + line + " " + ("\n" if done == self.total else ""))
        else:
            tenth = 10 * done // max(self.total, 1)
            if tenth == self.last_tenth and done != self.total:
                return
            self.last_tenth = tenth
            self.stream.write(line + "\n")
        self.stream.flush()


def read_profile(path):
    """(CameraModel, (yaw, pitch, roll), its [fit] as a dict) of an
    operator profile, for a personal database; ValueError with the reason
    when it is not one."""
    import configparser
    from . import camera
    try:
        model = camera.read_profile(path)
        corr = camera.read_mount(path)
        cp = configparser.ConfigParser()
        cp.read(path)
        fit = dict(cp["fit"]) if "fit" in cp else {}
    except (camera.CameraFileError, ValueError, KeyError, configparser.Error) as e:
        raise ValueError(f"{path}: not an operator profile: {e}") from e
    if abs(corr[0]) > 90 or abs(corr[1]) > 90 or abs(corr[2]) > 180:
        raise ValueError(f"{path}: [mount] out of range (yaw, pitch within 90 deg, roll within 180)")
    return model, corr, fit


class _PoolMap:
    """The local process pool: fn over tasks, results in order."""

    def __init__(self, jobs):
        self.pool = Pool(jobs or os.cpu_count() or 1)

    def __call__(self, fn, tasks):
        return self.pool.imap(fn, tasks, chunksize=32)

    def close(self):
        self.pool.terminate()  # stops the workers on the surplus
        self.pool.join()


class _DaskMap:
    """A dask.distributed cluster (db_tools.cluster): the same, in order."""

    def __init__(self, scheduler, quiet):
        from . import cluster
        self.cluster = cluster
        self.session = cluster.using(scheduler)
        self.client = self.session.__enter__()
        self.gens = []
        if not quiet:
            cluster.note(self.client)

    def __call__(self, fn, tasks):
        g = self.cluster.ordered_map(self.client, fn, tasks)
        self.gens.append(g)
        return g

    def close(self):
        for g in self.gens:
            g.close()  # cancels what was submitted and not taken
        self.session.__exit__(None, None, None)


def _header(views, shp, mnt, model, corr, stamp, entries, n_shapes, n_mounts, seed, norm, rect):
    """The built database's header: its description, camera, mount, part table, build id."""
    poses, rendered = views.poses(), views.added
    width, height = (model.width, model.height) if model else (rd.WIDTH, rd.HEIGHT)
    region = f"whole {width}x{height} frame" if not any(rect[2:]) else f"rectangle {tuple(rect)}"
    personal = (f"personal: {model.model} camera {width}x{height} fx {model.fx:.1f}, turned yaw {corr[0]:+.2f}, "
                f"pitch {corr[1]:+.2f}, roll {corr[2]:+.2f} deg; " if model else "")
    desc = (f"{personal}db_tools build: {entries} distinct entries from {rendered} rendered poses (identical views "
            f"merged, joints their mean), seed {seed}; normalization {norm}"
            f"{', ' + region if norm == 'fixed' else ''}; "
            f"shapes: " + "; ".join(s.describe() for s in shp) + ". mounts: " +
            "; ".join(m.describe() for m in mnt))
    cam = None if model is None else (model.model, model.fx, model.fy, model.cx, model.cy, tuple(model.coeffs()))
    # the edge-region area the features are made with (the library's default, hp_params_default)
    return hpdb.Header(norm_mode=hpdb.NORM[norm], fixed_rect=tuple(rect), edge_min_area=hp.params().edge_min_area,
                       description=desc[:hpdb.TEXT_LEN - 1],
                       frame_width=width, frame_height=height, camera=cam, mount=tuple(float(v) for v in corr),
                       part_blocks=part_regions(poses, shp, mnt, norm, rect, model=model),
                       build_id=build_id(entries, n_shapes, n_mounts, seed, norm, rect, stamp))


def build_id(entries, n_shapes, n_mounts, seed, norm, rect, stamp):
    """The header's build id of a build with these arguments (stamp: its family and profile)."""
    return hashlib.sha256(f"db_tools v3 {entries} {n_shapes} {n_mounts} {seed} {norm} {tuple(rect)}{stamp}".encode()
                          ).digest()[:16]


def build(out, entries=spec.DB_ENTRIES, n_shapes=3, n_mounts=3, seed=1, jobs=None, quiet=False, norm="fixed",
          rect=(0, 0, 0, 0), profile=None, scheduler=None, family="capsule"):
    """profile: an operator profile (hp_calibrate's): the personal database,
    rendered through its camera at its mount correction (every mount of
    the build turned by it), both recorded in the header. scheduler: None
    for the local pool of `jobs` processes; a dask.distributed address
    ('tcp://host:8786', 'local:N') or Client: the rendering on that cluster
    (db_tools.cluster), the same bytes. family: the hands' (FAMILIES;
    "mix", n_shapes capsule and n_shapes mesh hands, is the default
    database's: db_tools build's default; this function's stays the
    capsules of the small test databases), and the calibration's atlas of
    flat hands for it."""
    t0 = time.time()
    progress = Progress(entries)
    rng = np.random.default_rng(seed)
    shp, mnt = shapes(n_shapes, family=family), mounts(n_mounts)
    model, corr, stamp = None, (0.0, 0.0, 0.0), f" family {family}"
    hand = None
    if profile is not None:
        model, corr, fit = read_profile(profile)
        hand = fitted_hand(fit, n_shapes, family, build_id(entries, n_shapes, n_mounts, seed, norm, rect, stamp)) \
            if "hand_entry" in fit else None
        if hand is not None:
            shp = [scaled(hand, f, f"{hand.name}x{f:g}") for f in PERSONAL_SIZES]
            stamp += " hand " + hand.describe()
        mnt = [turned(m, corr) for m in mnt]
        stamp += f" profile {model.model} {model.width}x{model.height} {model.fx!r} {model.fy!r} {model.cx!r} " \
                f"{model.cy!r} {model.coeffs()!r} {tuple(corr)!r}"
    combos = [(s, m) for s in shp for m in mnt]
    # Candidates in a fixed order; workers drop those whose fingers
    # intersect (for the shape they are rendered with). A candidate whose
    # features (silhouette, ridge and HLAC, all the search sees) equal an
    # earlier entry's is merged into it: a search can never tell them apart,
    # so the entry answers with the mean of their poses (what the database
    # knows of such a view) instead of whichever came first, and the slot
    # goes to a view not yet in the database. The first `entries` distinct
    # views, in order, make the database: the same seed, the same bytes,
    # however many workers.
    # Shapes and mounts are taken in turn. The paper's grid (1,152 poses,
    # cycled) therefore meets the same combination on every cycle when
    # len(combos) divides 1,152 (the default's 24 shapes x 3 mounts do): each grid pose is rendered
    # with one hand and one mount, and its repeats merge into one heavy
    # entry. Rendering the repeats on every combination instead was
    # measured worse (docs/accuracy.md), so the order stays.
    # the entries go to the file as they come (hpdb.StreamWriter); what stays
    # here is the index of views and their poses (docs/scaling.md: memory)
    consts = hpdb.Header()
    writer = hpdb.StreamWriter(out, entries, consts.c1_q24, consts.c2_q24)
    views, no_hand, tried = Views(entries, writer.put), 0, 0
    work = None
    try:
        # First, the spec's calibration flat hand of every shape and of the
        # atlas's, at the nominal mount and a few mm off it: the views
        # hp_calibrate fits a worn camera's mount correction against
        # (docs/calibration.md); then the poses.
        # a personal database's hand is among its shapes already: the atlas
        # without it (else its two identical views would be refused below)
        atlas = [a for a in atlas_shapes(family) if hand is None or a.name != hand.name]
        cal_views = calibration_views(shp + atlas)
        if len(cal_views) > MAX_CALIBRATION_VIEWS:
            raise ValueError(f"{len(cal_views)} calibration views ({len(shp)} shapes and {len(atlas)} atlas hands, "
                             f"{len(ATLAS_OFFSETS_MM)} views each): hp_calibrate reads at most "
                             f"{MAX_CALIBRATION_VIEWS}; build with fewer --shapes")
        for s, off in cal_views[:max(entries, 0)]:
            m = dataclasses.replace(mnt[0], dx=mnt[0].dx + off.dx, dy=mnt[0].dy + off.dy, dz=mnt[0].dz + off.dz)
            r = _work((ps.FLAT_HAND, s, m, norm, rect, model))
            if r is not None and views.n < entries and not views.add(r[0], r[1], r[2], ps.FLAT_HAND):
                raise RuntimeError(f"two calibration views of the database are alike ({s.name}, {off.name}): "
                                   "a profile's hand_entry would name the wrong hand")
        n_cal = views.n  # not counted in the batch sizes: the poses drawn stay those of a build without them
        work = _PoolMap(jobs) if scheduler is None else _DaskMap(scheduler, quiet)
        while views.n < entries:
            cand = ps.candidates(int((entries - (views.n - n_cal)) * 1.5) + 16, rng)
            tasks = [(p, *combos[(tried + k) % len(combos)], norm, rect, model) for k, p in enumerate(cand)]
            tried += len(cand)
            for (p, *_), r in zip(tasks, work(_work, tasks)):
                if views.n == entries:
                    break  # the surplus is stopped when the work closes
                if r is None:
                    continue
                if views.add(r[0], r[1], r[2], p):
                    no_hand += r[3] != hp.HP_OK
                    if not quiet and (views.n % 256 == 0 or views.n == entries):
                        progress(views.n)
        views.flush()
        work.close()
        work = None
        writer.finish(_header(views, shp, mnt, model, corr, stamp, entries, n_shapes, n_mounts, seed, norm, rect),
                      np.rint(views.poses() * 100).astype(np.int16), np.minimum(views.count[:views.n], 65535))
    except BaseException:
        writer.abort()  # no partial file
        raise
    finally:
        if work is not None:
            work.close()
    rendered = views.added
    return {"entries": entries, "seconds": time.time() - t0, "no_hand": no_hand, "path": str(out),
            "rendered": rendered, "largest_merge": int(views.count.max()) if entries else 0}
