"""Render a sphear-gen scene export with Blender Cycles (CPU).

    blender -b --factory-startup -P bench/cycles/render_cycles.py -- DIR --spp N --out X.exr
            [--threads 2] [--seed S]

DIR is the folder `sphear-gen scene export RECIPE --only I -o DIR` wrote (format "sphear-gen
scene 1", see docs/render.md). The scene is rebuilt from the files alone:

- world: ours is +y up; Blender's +z up. Every position and direction goes through
  M = (x, y, z) -> (x, -z, y) (a proper rotation, so handedness and the HDRI's rotation sense
  carry over);
- head mesh: head.obj (positions, UVs, our vertex normals as custom split normals), one material
  slot per materials.json entry, per-triangle material from the 'usemtl' groups;
- materials: Principled BSDF for our LAYERED (base colour x albedo map, roughness x roughness
  map with the same GGX alpha = roughness^2, specular from ior: F0 = ((n-1)/(n+1))^2 = 0.08 x
  Principled specular, tangent-space normal map); Diffuse BSDF (Lambert) for DIFFUSE; Glass for
  DIELECTRIC (thin: Fresnel mix of transparent and glossy; transparent to shadow, diffuse and
  glossy rays, as our "caustics off" rule crosses it straight there); Principled Hair BSDF in the melanin
  parametrisation for HAIR (melanin = 1 - exp(-(eu + pheo)), redness = pheo / (eu + pheo)).
  README.md lists what does not carry over;
- strands: strands.bin as one mesh of edge chains per hair material, turned into curves by a
  geometry-nodes modifier (Mesh to Curve, Set Curve Radius from the per-point radius), so Cycles
  traces them as curve primitives (ribbons, like ours);
- camera: from K, R, t (OpenCV): horizontal sensor fit, lens = fx * sensor / width, shift for
  the principal point; box pixel filter of width 1 (ours: box over the pixel);
- world: the HDRI as an environment texture, turned by a mapping node so our lat-long
  convention and rotation_deg hold, strength 2^exposure_ev; the key light as a sun of strength
  = irradiance and angle 0;
- settings: spp (no adaptive sampling, no denoising), max_bounces = max_depth - 1, indirect
  clamp 8 (as ours), refractive caustics off (our "caustics off" rule), CPU, --threads threads.

Prints one line "cycles_timing process_cpu_s=... render_cpu_s=... render_wall_s=...
sync_wall_s=... pathtrace_wall_s=...": process_cpu is the CPU time (user+sys, all threads) of
the script (import included; Blender's own start-up is measured by the caller, compare.py),
render_cpu/render_wall the render call (sync, BVH, path tracing, writing), sync_wall and
pathtrace_wall Cycles' own phase times (its synchronization_time and render_time, which it
stamps into the EXR header; wall clock only).
"""
import json
import math
import os
import struct
import sys
import time

import bpy
import numpy as np

T0_CPU = time.process_time()
T0_WALL = time.time()


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    a = {"dir": None, "spp": None, "out": None, "threads": 2, "seed": 0}
    i = 0
    while i < len(argv):
        k = argv[i]
        if k in ("--spp", "--out", "--threads", "--seed"):
            a[k[2:]] = argv[i + 1]
            i += 2
        elif a["dir"] is None and not k.startswith("-"):
            a["dir"] = k
            i += 1
        else:
            sys.exit("render_cycles.py: unknown argument %r" % k)
    if not a["dir"] or not a["out"]:
        sys.exit("usage: blender -b -P render_cycles.py -- DIR --spp N --out X.exr")
    return a


M = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=np.float64)  # ours -> Blender


def to_b(v):
    return (np.asarray(v, dtype=np.float64) @ M.T)


# ---- mesh ----------------------------------------------------------------------------------

def read_obj(path):
    vs, vts, vns, faces, fmat = [], [], [], [], []
    cur = ""
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                vs.append(line[2:])
            elif line.startswith("vt "):
                vts.append(line[3:])
            elif line.startswith("vn "):
                vns.append(line[3:])
            elif line.startswith("f "):
                faces.append(line[2:])
                fmat.append(cur)
            elif line.startswith("usemtl "):
                cur = line[7:].strip()
    P = np.array(" ".join(vs).split(), dtype=np.float64).reshape(-1, 3)
    UV = np.array(" ".join(vts).split(), dtype=np.float64).reshape(-1, 2)
    N = np.array(" ".join(vns).split(), dtype=np.float64).reshape(-1, 3)
    # faces are v/v/v with one shared index per corner
    idx = np.array(" ".join(faces).replace("/", " ").split(), dtype=np.int64).reshape(-1, 3, 3)[:, :, 0] - 1
    return P, UV, N, idx, fmat


def set_colorspace(img, linear):
    names = ["Linear", "Linear Rec.709", "Linear BT.709"] if linear else ["Non-Color", "Raw"]
    for n in names:
        try:
            img.colorspace_settings.name = n
            return
        except TypeError:
            continue


def image_node(nt, path, linear):
    img = bpy.data.images.load(path, check_existing=True)
    set_colorspace(img, linear)
    n = nt.nodes.new("ShaderNodeTexImage")
    n.image = img
    n.interpolation = "Linear"
    n.extension = "REPEAT"
    return n


def make_material(d, root):
    mat = bpy.data.materials.new(d["name"])
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    t = d["type"]
    if t == "hair":
        h = nt.nodes.new("ShaderNodeBsdfHairPrincipled")
        h.parametrization = "MELANIN"
        eu, ph = d["eumelanin"], d["pheomelanin"]
        q = eu + ph
        h.inputs["Melanin"].default_value = 1.0 - math.exp(-q)
        h.inputs["Melanin Redness"].default_value = ph / q if q > 0 else 0.0
        h.inputs["Roughness"].default_value = d["roughness"]
        h.inputs["Radial Roughness"].default_value = d["azimuthal_roughness"]
        h.inputs["Coat"].default_value = 0.0
        h.inputs["IOR"].default_value = 1.55
        h.inputs["Offset"].default_value = math.radians(d["cuticle_tilt_deg"])
        h.inputs["Random Color"].default_value = 0.0
        h.inputs["Random Roughness"].default_value = 0.0
        nt.links.new(h.outputs[0], out.inputs["Surface"])
        return mat
    if t == "dielectric":
        if d["thin"]:
            fr = nt.nodes.new("ShaderNodeFresnel")
            fr.inputs["IOR"].default_value = d["ior"]
            tr = nt.nodes.new("ShaderNodeBsdfTransparent")
            gl = nt.nodes.new("ShaderNodeBsdfGlossy")
            gl.distribution = "SHARP"
            mx = nt.nodes.new("ShaderNodeMixShader")
            nt.links.new(fr.outputs[0], mx.inputs[0])
            nt.links.new(tr.outputs[0], mx.inputs[1])
            nt.links.new(gl.outputs[0], mx.inputs[2])
            surf = mx.outputs[0]
        else:
            g = nt.nodes.new("ShaderNodeBsdfGlass")
            g.distribution = "SHARP"
            g.inputs["IOR"].default_value = d["ior"]
            surf = g.outputs[0]
        # our rule: a dielectric met after a non-specular vertex (and by shadow rays) is crossed
        # straight; camera rays and specular continuations see it
        lp = nt.nodes.new("ShaderNodeLightPath")
        m1 = nt.nodes.new("ShaderNodeMath")
        m1.operation = "MAXIMUM"
        m2 = nt.nodes.new("ShaderNodeMath")
        m2.operation = "MAXIMUM"
        nt.links.new(lp.outputs["Is Shadow Ray"], m1.inputs[0])
        nt.links.new(lp.outputs["Is Diffuse Ray"], m1.inputs[1])
        nt.links.new(m1.outputs[0], m2.inputs[0])
        nt.links.new(lp.outputs["Is Glossy Ray"], m2.inputs[1])
        straight = nt.nodes.new("ShaderNodeBsdfTransparent")
        mx2 = nt.nodes.new("ShaderNodeMixShader")
        nt.links.new(m2.outputs[0], mx2.inputs[0])
        nt.links.new(surf, mx2.inputs[1])
        nt.links.new(straight.outputs[0], mx2.inputs[2])
        nt.links.new(mx2.outputs[0], out.inputs["Surface"])
        return mat
    uvn = nt.nodes.new("ShaderNodeUVMap")
    uvn.uv_map = "UVMap"
    col = nt.nodes.new("ShaderNodeRGB")
    col.outputs[0].default_value = (*d["albedo"], 1.0)
    base = col.outputs[0]
    if d.get("albedo_map"):
        tex = image_node(nt, os.path.join(root, d["albedo_map"]), True)
        nt.links.new(uvn.outputs[0], tex.inputs[0])
        mul = nt.nodes.new("ShaderNodeMixRGB")
        mul.blend_type = "MULTIPLY"
        mul.inputs[0].default_value = 1.0
        nt.links.new(col.outputs[0], mul.inputs[1])
        nt.links.new(tex.outputs["Color"], mul.inputs[2])
        base = mul.outputs[0]
    normal = None
    if d.get("normal_map"):
        tex = image_node(nt, os.path.join(root, d["normal_map"]), False)
        nt.links.new(uvn.outputs[0], tex.inputs[0])
        nm = nt.nodes.new("ShaderNodeNormalMap")
        nm.space = "TANGENT"
        nm.uv_map = "UVMap"
        nm.inputs["Strength"].default_value = d.get("normal_strength", 1.0)
        nt.links.new(tex.outputs["Color"], nm.inputs["Color"])
        normal = nm.outputs[0]
    if t == "diffuse":
        b = nt.nodes.new("ShaderNodeBsdfDiffuse")
        b.inputs["Roughness"].default_value = 0.0  # Lambert
        nt.links.new(base, b.inputs["Color"])
        if normal is not None:
            nt.links.new(normal, b.inputs["Normal"])
        nt.links.new(b.outputs[0], out.inputs["Surface"])
        return mat
    # layered -> Principled
    b = nt.nodes.new("ShaderNodeBsdfPrincipled")
    b.distribution = "GGX"
    b.subsurface_method = "BURLEY"
    b.inputs["Subsurface"].default_value = 0.0
    b.inputs["Sheen"].default_value = 0.0
    b.inputs["Clearcoat"].default_value = 0.0
    nt.links.new(base, b.inputs["Base Color"])
    n = d["ior"]
    f0 = ((n - 1) / (n + 1)) ** 2
    b.inputs["Specular"].default_value = min(1.0, d["specular"] * f0 / 0.08)
    b.inputs["IOR"].default_value = n
    rough = nt.nodes.new("ShaderNodeValue")
    rough.outputs[0].default_value = d["roughness"]
    if d.get("roughness_map"):
        tex = image_node(nt, os.path.join(root, d["roughness_map"]), False)
        nt.links.new(uvn.outputs[0], tex.inputs[0])
        mul = nt.nodes.new("ShaderNodeMath")
        mul.operation = "MULTIPLY"
        nt.links.new(rough.outputs[0], mul.inputs[0])
        nt.links.new(tex.outputs["Color"], mul.inputs[1])
        nt.links.new(mul.outputs[0], b.inputs["Roughness"])
    else:
        nt.links.new(rough.outputs[0], b.inputs["Roughness"])
    if normal is not None:
        nt.links.new(normal, b.inputs["Normal"])
    nt.links.new(b.outputs[0], out.inputs["Surface"])
    return mat


def build_head(root, scn, mats_by_name):
    P, UV, N, idx, fmat = read_obj(os.path.join(root, scn["mesh"]["obj"]))
    me = bpy.data.meshes.new("head")
    me.vertices.add(len(P))
    me.vertices.foreach_set("co", to_b(P).astype(np.float32).ravel())
    nt = len(idx)
    me.loops.add(3 * nt)
    me.loops.foreach_set("vertex_index", idx.astype(np.int32).ravel())
    me.polygons.add(nt)
    me.polygons.foreach_set("loop_start", (np.arange(nt, dtype=np.int32) * 3))
    me.polygons.foreach_set("loop_total", np.full(nt, 3, dtype=np.int32))
    me.update()
    uvl = me.uv_layers.new(name="UVMap")
    uvl.data.foreach_set("uv", UV[idx.ravel()].astype(np.float32).ravel())
    names = list(mats_by_name.keys())
    for nm in names:
        me.materials.append(mats_by_name[nm])
    slot = {nm: i for i, nm in enumerate(names)}
    me.polygons.foreach_set("material_index", np.array([slot[m] for m in fmat], dtype=np.int32))
    me.polygons.foreach_set("use_smooth", np.ones(nt, dtype=bool))
    me.use_auto_smooth = True
    me.normals_split_custom_set_from_vertices([tuple(n) for n in to_b(N)])
    ob = bpy.data.objects.new("head", me)
    bpy.context.scene.collection.objects.link(ob)
    return len(P), nt


# ---- strands -------------------------------------------------------------------------------

def read_strands(path):
    with open(path, "rb") as f:
        b = f.read()
    if b[:8] != b"SPSTRND1":
        sys.exit("%s: not a sphear-gen strands file" % path)
    ver, ns = struct.unpack_from("<ii", b, 8)
    (npts,) = struct.unpack_from("<q", b, 16)
    o = 24
    count = np.frombuffer(b, "<i4", ns, o); o += 4 * ns
    mat = np.frombuffer(b, "<i4", ns, o); o += 4 * ns
    label = np.frombuffer(b, "<i4", ns, o); o += 4 * ns
    pts = np.frombuffer(b, "<f4", 4 * npts, o).reshape(-1, 4)
    return count, mat, label, pts


def hair_node_group():
    """Geometry nodes for a Curves object (what Cycles 3.4 traces as hair curves): the geometry
    of the object in the "Source" input (a mesh of edge chains) as curves, radius from the mesh's
    per-point "sp_radius", material from the "Material" input."""
    ng = bpy.data.node_groups.new("sp_strands", "GeometryNodeTree")
    ng.inputs.new("NodeSocketGeometry", "Geometry")
    ng.inputs.new("NodeSocketObject", "Source")
    ng.inputs.new("NodeSocketMaterial", "Material")
    ng.outputs.new("NodeSocketGeometry", "Geometry")
    gi = ng.nodes.new("NodeGroupInput")
    go = ng.nodes.new("NodeGroupOutput")
    oi = ng.nodes.new("GeometryNodeObjectInfo")
    oi.transform_space = "ORIGINAL"
    m2c = ng.nodes.new("GeometryNodeMeshToCurve")
    rad = ng.nodes.new("GeometryNodeSetCurveRadius")
    na = ng.nodes.new("GeometryNodeInputNamedAttribute")
    na.data_type = "FLOAT"
    na.inputs["Name"].default_value = "sp_radius"
    sm = ng.nodes.new("GeometryNodeSetMaterial")
    ng.links.new(gi.outputs["Source"], oi.inputs["Object"])
    ng.links.new(oi.outputs["Geometry"], m2c.inputs["Mesh"])
    ng.links.new(m2c.outputs[0], rad.inputs["Curve"])
    # the Named Attribute node has one "Attribute" output per data type: take the float one
    ng.links.new([o for o in na.outputs if o.enabled][0], rad.inputs["Radius"])
    ng.links.new(rad.outputs[0], sm.inputs["Geometry"])
    ng.links.new(gi.outputs["Material"], sm.inputs["Material"])
    ng.links.new(sm.outputs[0], go.inputs[0])
    return ng


def build_strands(root, scn, mats):
    path = os.path.join(root, scn["strands"]["file"])
    count, smat, label, pts = read_strands(path)
    if len(count) == 0:
        return 0
    first = np.concatenate([[0], np.cumsum(count)[:-1]])
    ng = hair_node_group()
    for mi in np.unique(smat):
        sel = np.nonzero(smat == mi)[0]
        rows = np.concatenate([np.arange(first[i], first[i] + count[i]) for i in sel])
        p = pts[rows]
        # edges between consecutive points of each strand
        starts = np.concatenate([[0], np.cumsum(count[sel])[:-1]])
        e = np.concatenate([np.stack([s + np.arange(c - 1), s + np.arange(1, c)], 1)
                            for s, c in zip(starts, count[sel])])
        me = bpy.data.meshes.new("strands_src_%d" % mi)
        me.vertices.add(len(p))
        me.vertices.foreach_set("co", to_b(p[:, :3]).astype(np.float32).ravel())
        me.edges.add(len(e))
        me.edges.foreach_set("vertices", e.astype(np.int32).ravel())
        a = me.attributes.new("sp_radius", "FLOAT", "POINT")
        a.data.foreach_set("value", p[:, 3].astype(np.float32))
        me.update()
        src = bpy.data.objects.new("strands_src_%d" % mi, me)
        bpy.context.scene.collection.objects.link(src)
        src.hide_render = True
        cv = bpy.data.hair_curves.new("strands_%d" % mi)
        cv.materials.append(mats[int(mi)])
        ob = bpy.data.objects.new("strands_%d" % mi, cv)
        bpy.context.scene.collection.objects.link(ob)
        mod = ob.modifiers.new("strands", "NODES")
        mod.node_group = ng
        mod[ng.inputs["Source"].identifier] = src
        mod[ng.inputs["Material"].identifier] = mats[int(mi)]
    return len(count)


# ---- camera, world, settings ---------------------------------------------------------------

def build_camera(scn):
    c = scn["camera"]
    K, R, t = np.array(c["K"]), np.array(c["R"]), np.array(c["t"])
    W, H = c["width"], c["height"]
    cam = bpy.data.cameras.new("cam")
    cam.sensor_fit = "HORIZONTAL"
    cam.sensor_width = 36.0
    cam.lens = K[0, 0] * 36.0 / W
    m = max(W, H)
    cam.shift_x = (W / 2 - K[0, 2]) / m
    cam.shift_y = (K[1, 2] - H / 2) / m
    cam.clip_start = 0.01
    cam.clip_end = 100.0
    ob = bpy.data.objects.new("cam", cam)
    bpy.context.scene.collection.objects.link(ob)
    Rcw = R.T @ np.diag([1.0, -1.0, -1.0])  # Blender camera axes (x, y up, -z forward) in our world
    C = -R.T @ t
    import mathutils
    mw = mathutils.Matrix.Identity(4)
    Rb = M @ Rcw
    for i in range(3):
        for j in range(3):
            mw[i][j] = Rb[i, j]
        mw[i][3] = (M @ C)[i]
    ob.matrix_world = mw
    bpy.context.scene.camera = ob
    if abs(K[0, 0] - K[1, 1]) > 1e-3 * K[0, 0]:
        print("render_cycles.py: warning: fx != fy; Blender has square pixels, fx used")
    return W, H


def build_world(scn):
    l, bg = scn["lighting"], scn["background"]
    w = bpy.data.worlds.new("world")
    w.use_nodes = True
    nt = w.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputWorld")
    tc = nt.nodes.new("ShaderNodeTexCoord")
    mp = nt.nodes.new("ShaderNodeMapping")
    mp.vector_type = "VECTOR"
    # Cycles' lat-long centre is +X (u = 0.5 - atan2(y, x) / 2 pi), ours is our -z = Blender +Y:
    # the lookup vector is Rz(-90 deg) Rz(-rotation_deg) d
    mp.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(-90.0 - l["rotation_deg"]))
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    env.image = bpy.data.images.load(l["hdri"], check_existing=True)
    set_colorspace(env.image, True)
    env.interpolation = "Linear"
    bgn = nt.nodes.new("ShaderNodeBackground")
    bgn.inputs["Strength"].default_value = 2.0 ** l["exposure_ev"]
    nt.links.new(tc.outputs["Generated"], mp.inputs["Vector"])
    nt.links.new(mp.outputs[0], env.inputs["Vector"])
    nt.links.new(env.outputs["Color"], bgn.inputs["Color"])
    shader = bgn.outputs[0]
    if bg["mode"] == "color":
        cb = nt.nodes.new("ShaderNodeBackground")
        cb.inputs["Color"].default_value = (*bg["color"], 1.0)
        lp = nt.nodes.new("ShaderNodeLightPath")
        mx = nt.nodes.new("ShaderNodeMixShader")
        nt.links.new(lp.outputs["Is Camera Ray"], mx.inputs[0])
        nt.links.new(shader, mx.inputs[1])
        nt.links.new(cb.outputs[0], mx.inputs[2])
        shader = mx.outputs[0]
    nt.links.new(shader, out.inputs["Surface"])
    w.cycles.sampling_method = "MANUAL"
    w.cycles.sample_map_resolution = max(env.image.size[0], 64)
    bpy.context.scene.world = w
    bpy.context.scene.render.film_transparent = bg["mode"] == "hdri_blur"
    if l["key_light"] and max(l["key_irradiance"]) > 0:
        import mathutils
        sun = bpy.data.lights.new("key", "SUN")
        sun.energy = float(max(l["key_irradiance"]))
        sun.color = tuple(np.array(l["key_irradiance"]) / max(l["key_irradiance"]))
        sun.angle = 0.0
        ob = bpy.data.objects.new("key", sun)
        d = to_b(np.array(l["key_dir"], dtype=np.float64))
        d = d / np.linalg.norm(d)
        ob.rotation_euler = mathutils.Vector(d).to_track_quat("Z", "Y").to_euler()
        bpy.context.scene.collection.objects.link(ob)


def settings(scn, a):
    r = scn["render"]
    s = bpy.context.scene
    s.render.engine = "CYCLES"
    cy = s.cycles
    cy.device = "CPU"
    cy.samples = int(a["spp"] or r["spp"])
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.seed = int(a["seed"])
    b = max(0, r["max_depth"] - 1)
    cy.max_bounces = b
    cy.diffuse_bounces = b
    cy.glossy_bounces = b
    cy.transmission_bounces = b
    cy.volume_bounces = 0
    cy.transparent_max_bounces = 16
    cy.sample_clamp_direct = 0.0
    cy.sample_clamp_indirect = float(r["clamp_indirect"])
    cy.caustics_refractive = False
    cy.caustics_reflective = True
    cy.filter_type = "BOX"
    cy.filter_width = 1.0
    s.cycles_curves.shape = "RIBBONS"
    s.render.resolution_x = r["width"]
    s.render.resolution_y = r["height"]
    s.render.resolution_percentage = 100
    s.render.threads_mode = "FIXED"
    s.render.threads = int(a["threads"])
    s.render.image_settings.file_format = "OPEN_EXR"
    s.render.image_settings.color_depth = "32"
    s.render.image_settings.color_mode = "RGBA"
    s.view_settings.view_transform = "Standard"
    s.view_settings.look = "None"
    s.view_settings.exposure = 0.0
    s.view_settings.gamma = 1.0


def exr_times(path):
    """Cycles' own phase times (wall seconds) from the EXR header it wrote: string attributes
    cycles.<view layer>.synchronization_time / render_time ("MM:SS.ss")."""
    out = {}
    with open(path, "rb") as f:
        b = f.read(1 << 16)
    o = 8  # magic + version
    while o < len(b) and b[o] != 0:
        e = b.index(b"\0", o)
        name = b[o:e].decode("latin-1")
        e2 = b.index(b"\0", e + 1)
        typ = b[e + 1:e2].decode("latin-1")
        (size,) = struct.unpack_from("<i", b, e2 + 1)
        val = b[e2 + 5:e2 + 5 + size]
        o = e2 + 5 + size
        if typ == "string" and name.startswith("cycles.") and name.endswith("_time"):
            parts = val.decode("latin-1").split(":")
            secs = sum(float(x) * 60 ** k for k, x in enumerate(reversed(parts)))
            out[name.split(".")[-1]] = secs
    return out


def main():
    a = parse_args()
    root = a["dir"]
    with open(os.path.join(root, "scene.json")) as f:
        scn = json.load(f)
    if scn.get("format") != "sphear-gen scene 1":
        sys.exit("%s/scene.json: format %r, expected 'sphear-gen scene 1'" % (root, scn.get("format")))
    with open(os.path.join(root, scn["materials"])) as f:
        mats_j = json.load(f)["materials"]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    mats = [make_material(d, root) for d in mats_j]
    head_names = {d["name"]: mats[d["id"]] for d in mats_j if d["type"] != "hair"}
    nv, nt = build_head(root, scn, head_names)
    ns = build_strands(root, scn, mats)
    build_camera(scn)
    build_world(scn)
    settings(scn, a)
    s = bpy.context.scene
    s.render.filepath = os.path.abspath(a["out"])
    c0, w0 = time.process_time(), time.time()
    bpy.ops.render.render(write_still=True)
    c1, w1 = time.process_time(), time.time()
    st = exr_times(s.render.filepath)
    print("cycles_scene vertices=%d triangles=%d strands=%d spp=%d size=%dx%d" %
          (nv, nt, ns, s.cycles.samples, s.render.resolution_x, s.render.resolution_y))
    print("cycles_timing process_cpu_s=%.3f render_cpu_s=%.3f render_wall_s=%.3f sync_wall_s=%.3f "
          "pathtrace_wall_s=%.3f" % (c1 - T0_CPU, c1 - c0, w1 - w0, st.get("synchronization_time", -1),
                                     st.get("render_time", -1)))
    sys.stdout.flush()


main()
