"""Convert the WebXR Input Profiles' generic right hand (right.glb: a
skinned mesh, its 25-joint WebXR skeleton and skin weights, MIT) into
db_tools/meshes/webxr-hand/hand.npz, in the hand frame H of
docs/hand-model.md and in millimetres, in the layout of the MakeHuman
hand's file (tools/extract_hand_mesh.py), so that db_tools/mesh_hand.py
poses either.

    python tools/extract_webxr_hand.py RIGHT_GLB OUT.npz

RIGHT_GLB is packages/assets/profiles/generic-hand/right.glb of
https://github.com/immersive-web/webxr-input-profiles. What is kept
(db_tools/meshes/webxr-hand/README.md):

- every vertex and triangle of the hand's one mesh;
- per vertex the weights of 16 bones: 'palm' (the wrist and the four
  finger metacarpals), then the thumb's metacarpal, proximal and distal
  phalanges and each finger's three phalanges (a '-tip' joint's weight
  goes to the bone it ends); renormalized;
- the joints: thumb CMC, MCP, IP, tip (the WebXR thumb-metacarpal,
  -phalanx-proximal, -phalanx-distal, -tip), each finger's MCP, PIP, DIP
  and tip (its -phalanx-proximal, -intermediate, -distal, -tip), as the
  file's joint nodes place them at rest.
"""
import json
import struct
import sys

import numpy as np

CHAINS = [("thumb", "thumb"), ("index", "index-finger"), ("middle", "middle-finger"), ("ring", "ring-finger"),
          ("little", "pinky-finger")]
BONES = ["palm"] + [f"{name}{k}" for name, _ in CHAINS for k in (1, 2, 3)]
M_TO_MM = 1000.0  # glTF's unit is the metre
COMPONENTS = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def read_glb(path):
    """The glTF JSON and its binary chunk."""
    b = open(path, "rb").read()
    magic, version, _ = struct.unpack("<4sII", b[:12])
    if magic != b"glTF" or version != 2:
        sys.exit(f"{path}: not a binary glTF 2.0 file")
    n, kind = struct.unpack("<II", b[12:20])
    gltf = json.loads(b[20:20 + n])
    m, kind2 = struct.unpack("<II", b[20 + n:28 + n])
    if kind != 0x4E4F534A or kind2 != 0x004E4942:
        sys.exit(f"{path}: its chunks are not JSON then BIN")
    return gltf, b[28 + n:28 + n + m]


def accessor(gltf, binary, k):
    a = gltf["accessors"][k]
    view = gltf["bufferViews"][a["bufferView"]]
    dtype = np.dtype(COMPONENTS[a["componentType"]])
    width = WIDTH[a["type"]]
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    stride = view.get("byteStride", dtype.itemsize * width)
    if stride != dtype.itemsize * width:
        sys.exit("interleaved buffer views are not read")
    return np.frombuffer(binary, dtype, a["count"] * width, start).reshape(a["count"], width)


def quat_matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def node_matrix(n):
    m = np.eye(4)
    m[:3, :3] = quat_matrix(n.get("rotation", [0, 0, 0, 1])) * np.asarray(n.get("scale", [1, 1, 1]))
    m[:3, 3] = n.get("translation", [0, 0, 0])
    return m


def world_matrices(gltf):
    """Each node's matrix in the scene (its parents' times its own)."""
    parent = {c: i for i, n in enumerate(gltf["nodes"]) for c in n.get("children", [])}
    out = {}

    def world(i):
        if i not in out:
            own = node_matrix(gltf["nodes"][i])
            out[i] = world(parent[i]) @ own if i in parent else own
        return out[i]
    return [world(i) for i in range(len(gltf["nodes"]))]


def hand_frame(at):
    """Origin, and rows x, y, z of H, from the rest joints (at: name -> position)."""
    o = at("middle-finger-phalanx-proximal")
    x = o - at("middle-finger-metacarpal")
    x /= np.linalg.norm(x)
    y = at("index-finger-phalanx-proximal") - at("pinky-finger-phalanx-proximal")
    y -= (y @ x) * x
    y /= np.linalg.norm(y)
    return o, np.stack([x, y, np.cross(x, y)])


def bone_of(joint_name):
    """Our bone (an index of BONES) for a WebXR joint node's name."""
    if joint_name == "wrist" or (joint_name.endswith("-metacarpal") and not joint_name.startswith("thumb")):
        return 0
    for c, (_, prefix) in enumerate(CHAINS):
        if joint_name.startswith(prefix + "-"):
            part = joint_name[len(prefix) + 1:]
            order = (["metacarpal", "phalanx-proximal", "phalanx-distal", "tip"] if c == 0 else
                     ["phalanx-proximal", "phalanx-intermediate", "phalanx-distal", "tip"])
            return 1 + 3 * c + min(order.index(part), 2)
    sys.exit(f"a joint this tool does not know: {joint_name}")


def main(glb, out):
    gltf, binary = read_glb(glb)
    mesh_nodes = [i for i, n in enumerate(gltf["nodes"]) if "mesh" in n and "skin" in n]
    if len(mesh_nodes) != 1 or len(gltf["meshes"][gltf["nodes"][mesh_nodes[0]]["mesh"]]["primitives"]) != 1:
        sys.exit(f"{glb}: not one skinned mesh of one primitive")
    node = gltf["nodes"][mesh_nodes[0]]
    prim = gltf["meshes"][node["mesh"]]["primitives"][0]
    skin = gltf["skins"][node["skin"]]
    worlds = world_matrices(gltf)
    # glTF skins in the scene's frame (the mesh node's own matrix is ignored)
    verts = accessor(gltf, binary, prim["attributes"]["POSITION"]).astype(float)
    tris = accessor(gltf, binary, prim["indices"]).reshape(-1, 3).astype(np.int32)
    joints = accessor(gltf, binary, prim["attributes"]["JOINTS_0"]).astype(int)
    weights = accessor(gltf, binary, prim["attributes"]["WEIGHTS_0"]).astype(float)
    inv_bind = accessor(gltf, binary, skin["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
    names = [gltf["nodes"][j]["name"] for j in skin["joints"]]
    # the bind pose: each vertex through its joints' world @ inverse bind (the identity at rest, checked)
    skin_m = np.array([worlds[j] @ inv_bind[k] for k, j in enumerate(skin["joints"])])
    moved = np.einsum("vk,vkij,vj->vi", weights, skin_m[joints], np.c_[verts, np.ones(len(verts))])[:, :3]
    if np.abs(moved - verts).max() > 1e-4:
        sys.exit(f"{glb}: the skeleton is not at its bind pose ({np.abs(moved - verts).max():.2g} m off)")
    position = {gltf["nodes"][j]["name"]: worlds[j][:3, 3] for j in skin["joints"]}
    origin, axes = hand_frame(position.__getitem__)
    to_h = lambda p: ((np.atleast_2d(p) - origin) @ axes.T) * M_TO_MM  # noqa: E731
    w = np.zeros((len(verts), len(BONES)))
    bones = np.array([bone_of(n) for n in names])
    for k in range(joints.shape[1]):
        np.add.at(w, (np.arange(len(verts)), bones[joints[:, k]]), weights[:, k])
    w /= w.sum(axis=1, keepdims=True)
    rest = []
    for c, (_, prefix) in enumerate(CHAINS):
        order = (["metacarpal", "phalanx-proximal", "phalanx-distal", "tip"] if c == 0 else
                 ["phalanx-proximal", "phalanx-intermediate", "phalanx-distal", "tip"])
        rest.append(to_h(np.array([position[f"{prefix}-{p}"] for p in order])))
    vh = to_h(verts)
    # glTF's triangles turn counter-clockwise seen from outside; the mesh file's turn the way
    # mesh_hand._facing expects, the MakeHuman hand's (its outward normals point out of the hand)
    centre = vh.mean(axis=0)
    n = np.cross(vh[tris[:, 1]] - vh[tris[:, 0]], vh[tris[:, 2]] - vh[tris[:, 0]])
    outward = np.einsum("ij,ij->i", n, vh[tris].mean(axis=1) - centre) > 0
    print(f"{outward.mean() * 100:.0f} % of the triangles turn outward as read")
    np.savez_compressed(out, vertices=vh.astype(np.float32), triangles=tris, weights=w.astype(np.float32),
                        joints=np.array(rest, dtype=np.float32), bones=np.array(BONES))
    print(f"{out}: {len(vh)} vertices, {len(tris)} triangles, {len(BONES)} bones")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip().splitlines()[7].strip())
    main(sys.argv[1], sys.argv[2])
