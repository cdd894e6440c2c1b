"""Pictures of poses for people: the estimated hand beside the true one,
both drawn from the side (the hand frame's x-z plane: fingers pointing
right, the back of the hand up, where the camera sits, a black triangle)
and from above, so that a figure in degrees becomes a hand one can look at.
"""
from pathlib import Path

import numpy as np

from . import evaluate, hand_model as hm


FINGER_SHADES = {"index": 1.0, "middle": 0.8, "ring": 0.62, "little": 0.46, "thumb": 1.0}


def _draw(ax, pose, shape, colour, title, plane, box):
    """The hand's spheres projected on plane (0, 2): from the side, (0, 1):
    from above; each finger a shade of colour so they can be told apart."""
    import matplotlib.colors as mc
    caps, palm = hm.capsules(pose, shape)
    base = np.array(mc.to_rgb(colour))
    i, j = plane
    for c, r in palm:
        ax.add_patch(_circle((c[i], c[j]), r, base * 0.5 + 0.5, 0.5))
    for k, (a, b, ra, rb) in enumerate(caps):
        name = (hm.FINGERS + ["thumb"])[k // 3]
        shade = base * FINGER_SHADES[name] if name != "thumb" else np.array([0.35, 0.35, 0.8])
        n = max(2, int(np.linalg.norm(b - a) / 2) + 1)
        for t in np.linspace(0, 1, n):
            p = a + t * (b - a)
            ax.add_patch(_circle((p[i], p[j]), ra + t * (rb - ra), np.clip(shade, 0, 1), 0.8))
    ax.plot([-55], [60 if j == 2 else 0], "k^", ms=7)  # the camera's nominal place
    ax.set_title(title, fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(box[0], box[1])
    ax.set_ylim(box[2], box[3])
    ax.set_xticks([])
    ax.set_yticks([])


def _box(poses, shape, plane):
    pts = []
    for pose in poses:
        caps, palm = hm.capsules(pose, shape)
        pts += [a for a, *_ in caps] + [b for _, b, *_ in caps] + [c for c, _ in palm] + [np.array([-55.0, 0, 60])]
    pts = np.array(pts)[:, plane]
    lo, hi = pts.min(0) - 20, pts.max(0) + 20
    return lo[0], hi[0], lo[1], hi[1]


def _circle(xy, r, colour, alpha):
    from matplotlib.patches import Circle
    return Circle(xy, r, color=colour, alpha=alpha, lw=0)


def side_by_side(truth, estimate, path, title, shape=None, camera=None):
    """One PNG: the true pose (degrees, the spec's joint order) on the
    left, the estimate on the right, the same hand shape; from the side
    (top row) and from above (bottom row). The thumb is blue, the fingers
    shades of the hand's colour, darkest the little finger. camera: the
    frame the camera saw (a PPM path), shown first, and a legend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t, e = np.asarray(truth, float), np.asarray(estimate, float)
    if camera is None:
        fig, axes = plt.subplots(2, 2, figsize=(8, 6))
        hands = axes
    else:
        from . import render
        fig = plt.figure(figsize=(12, 6))
        grid = fig.add_gridspec(2, 3, width_ratios=(1.5, 1, 1))
        cam = fig.add_subplot(grid[:, 0])
        cam.imshow(render.read_ppm(camera))
        cam.set_title("what the camera saw (on the back of the hand, looking at the fingers)", fontsize=9)
        cam.set_xticks([])
        cam.set_yticks([])
        hands = np.array([[fig.add_subplot(grid[r, c]) for c in (1, 2)] for r in (0, 1)])
    for row, (plane, view) in enumerate((((0, 2), "from the side"), ((0, 1), "from above"))):
        box = _box((t, e), shape, plane)
        _draw(hands[row, 0], t, shape, "#3f8f3f", f"true hand, {view}", plane, box)
        _draw(hands[row, 1], e, shape, "#d0641e", f"estimate, {view}", plane, box)
    if camera is not None:
        fig.text(0.5, 0.01, "green: the true hand; orange: the estimate; blue: the thumb; the fingers darker from "
                 "index to little; black triangle: the camera. Side views: fingertips to the right, the back of "
                 "the hand up.", ha="center", fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 1, 1) if camera is not None else (0, 0, 1, 1))
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def sequence_pictures(seq_dir, out_dir, estimate="est.csv", shape=None, count=3):
    """For a rendered and estimated sequence (truth.csv, estimate): the
    frames of least, median and largest mean error over the 20 joints
    (count of them, spread over that order), one picture each. Returns
    [(frame, MAE, path)]."""
    seq_dir, out_dir = Path(seq_dir), Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    tf, _, truth = evaluate.read_csv(seq_dir / "truth.csv")
    ef, ok, est = evaluate.read_csv(seq_dir / estimate)
    row = {f: i for i, f in enumerate(tf)}
    frames = [(f, float(np.mean(np.abs(e - truth[row[f]]))), truth[row[f]], e)
              for f, good, e in zip(ef, ok, est) if good and f in row]
    if not frames:
        return []
    frames.sort(key=lambda x: x[1])
    picks = sorted({int(round(k * (len(frames) - 1) / max(count - 1, 1))) for k in range(count)})
    done = []
    for k in picks:
        f, mae, t, e = frames[k]
        path = out_dir / f"{seq_dir.name}-frame{f:05d}.png"
        side_by_side(t, e, path, f"{seq_dir.name}, frame {f}: mean error {mae:.1f} deg over the 20 joints", shape)
        done.append((int(f), mae, path))
    return done


def _silhouette(frame, sampler):
    from . import libhandpose as hp
    ex = hp.Extractor(frame.shape[1], frame.shape[0], sampler=sampler)
    st, f = ex(frame, "rgb24")
    return hp.from_bitmap(f.silhouette).astype(bool) if st == hp.HP_OK else np.zeros((64, 64), bool)


def _overlay(ax, captured, reference, seen, title):
    """Captured silhouette orange, the database's green, both grey-white;
    what the worn camera does not see of the database's view dark blue."""
    img = np.zeros((64, 64, 3))
    img[~seen] = (0.12, 0.14, 0.30)
    img[seen & captured & ~reference] = (0.85, 0.40, 0.12)
    img[seen & reference & ~captured] = (0.25, 0.56, 0.25)
    img[seen & captured & reference] = (0.92, 0.92, 0.88)
    ax.imshow(img, interpolation="nearest")
    ax.set_title(title, fontsize=8)
    ax.axis("off")


def _skeleton(ax, joints, colour, label):
    """A flat hand's joints seen from the back of the hand (H's x up, +y to
    the left, as the camera on the back sees a right hand), bones as lines."""
    for chain in joints.values():
        pts = np.array([(0.0, 0.0, 0.0)] + [tuple(p) for p in chain])
        ax.plot(-pts[:, 1], pts[:, 0], "-o", color=colour, markersize=2, linewidth=1.2, label=label)
        label = None


def _shape_panel(ax, fitted, true):
    """The fitted hand's flat skeleton (green) over the true one (orange),
    with the middle finger's length and the knuckle breadth of each."""
    from .suites.shape_fit import hand_measures, joints_at_rest
    for shape, colour, who in ((true, (0.85, 0.40, 0.12), "true"), (fitted, (0.25, 0.56, 0.25), "fitted")):
        if shape is not None:
            _skeleton(ax, joints_at_rest(shape), colour, who)
    lines = []
    for shape, who in ((fitted, "fitted"), (true, "true")):
        if shape is not None:
            seg, length, breadth = hand_measures(shape)
            lines.append(f"{who}: middle {length:.0f} mm, knuckles {breadth:.0f} mm")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("the fitted shape, from the back of the hand:\n" + "\n".join(lines), fontsize=8)
    ax.tick_params(labelsize=6)


def _default_fitted_hand(header, fit):
    """The hand a profile's fit matched, when the database is the default
    build (its calibration hands are known from its arguments); else None."""
    from . import build, spec
    built = build.build_id(spec.DB_ENTRIES, spec.DB_SHAPES, 3, 1, "fixed", (0, 0, 0, 0), " family mix")
    if bytes(header.build_id) != built:
        return None
    return build.fitted_hand(fit, spec.DB_SHAPES, "mix", built)


def calibration_picture(db_path, recording, profile, path, frames=(0, 49, 75), true_shape=None):
    """One PNG for the calibration how-to: three frames of a calibration
    recording (the flat hand held, the fist, the spread), then the still
    flat hand's 64x64 silhouette over the database's nearest flat hand
    read without a correction, and over the fitted hand's (the profile's
    [fit] hand_entry; else the nearest) through the profile's fitted
    correction, counted where the worn camera sees, as hp_calibrate counts
    them; with a fitted hand, a last panel draws its shape (and
    true_shape's, a hand of any family, when known). Returns (share of the
    reference's pixels differing before, after)."""
    import configparser
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from . import camera, hpdb, libhandpose as hp, poses, render
    files = sorted(Path(recording).glob("*.ppm"))
    header, sec = hpdb.read(db_path, verify=False)

    def view(r):
        return hp.unpack_mask(np.asarray(r, "<u8").reshape(64, 1), 64).astype(bool)
    flat = np.all(np.abs(sec["joints"] / 100.0 - poses.FLAT_HAND) <= 0.5, axis=1)
    refs = [view(r) for r in sec["silhouettes"][flat]]
    cp = configparser.ConfigParser()
    cp.read(profile)
    entry = int(cp["fit"].get("hand_entry", -1)) if "fit" in cp else -1
    fitted_shape = _default_fitted_hand(header, cp["fit"]) if entry >= 0 else None
    cam = camera.read_profile(profile).to_hp()
    still = render.read_ppm(files[frames[0]])
    panels = 6 if fitted_shape is not None else 5
    fig, axes = plt.subplots(1, panels, figsize=(14 + 3 * (panels - 5), 3.1))
    for ax, k, what in zip(axes, frames, ("flat hand, held still", "fist", "spread")):
        ax.imshow(render.read_ppm(files[k]))
        ax.set_title(f"frame {k}: {what}", fontsize=8)
        ax.axis("off")
    shares = []
    for ax, mount, when in ((axes[3], (0.0, 0.0, 0.0), "no correction"),
                            (axes[4], camera.read_mount(profile), "fitted correction")):
        smp = hp.sampler(cam, mount)
        seen = (np.array(list(smp.x)) >= 0).reshape(64, 64)
        sil = _silhouette(still, smp)
        if when == "fitted correction" and entry >= 0:
            ref = view(sec["silhouettes"][entry])
        else:
            ref = min(refs, key=lambda r: np.count_nonzero((r ^ sil) & seen) / max(np.count_nonzero(r & seen), 1))
        shares.append(np.count_nonzero((ref ^ sil) & seen) / max(np.count_nonzero(ref & seen), 1))
        yaw, pitch, roll = mount
        _overlay(ax, sil, ref, seen, f"{when}:\nyaw {yaw:+.1f}, pitch {pitch:+.1f}, roll {roll:+.1f} deg,\n"
                                     f"{100 * shares[-1]:.0f} % of the pixels differ")
    if fitted_shape is not None:
        _shape_panel(axes[5], fitted_shape, true_shape)
    fig.suptitle("a calibration recording; its still flat hand (orange) over the database's (green), "
                 "unseen part of the view dark", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return tuple(shares)


def skin_masks_picture(frame_path, profile, path, title):
    """One PNG for docs/binarize.md: a frame, its mask under the fixed skin
    box and under the profile's learned skin. Returns the two masks' share
    of the frame."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from . import libhandpose as hp, render
    rgb = render.read_ppm(frame_path)
    box, _ = hp.binarize(rgb, "rgb24")
    learned, _ = hp.binarize(rgb, "rgb24", method="learned", lut=hp.skin_lut(profile))
    fig, axes = plt.subplots(1, 3, figsize=(12, 2.9))
    for ax, img, what in ((axes[0], rgb, "the frame"), (axes[1], box, f"fixed skin box: {100 * box.mean():.1f} % hand"),
                          (axes[2], learned, f"learned skin: {100 * learned.mean():.1f} % hand")):
        ax.imshow(img, cmap="gray" if img.ndim == 2 else None, vmin=0, vmax=1 if img.ndim == 2 else None)
        ax.set_title(what, fontsize=9)
        ax.axis("off")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return float(box.mean()), float(learned.mean())
