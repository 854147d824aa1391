"""Compiled per-pixel loops of the ray-cast camera (numba): ray set-up, the seabed planes, merging the solids'
hits, and the shading. MuJoCo's `mj_multiRay` still casts every ray that can reach a solid
(`auv_torchrl.sim.camera.raycast`); the planes are met in closed form as MuJoCo's ray_plane does (one-sided, within
the half-sizes when they are positive), and a ray whose only possible hit is a plane is not cast.

Shading follows the formulas of docs/CAMERA.md in float32, in the order of operations of the numpy camera
these loops replaced (the task's images are bit-identical to its).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_MINVAL = 1e-15  # mjMINVAL: a ray parallel to a plane (or leaving it) misses it
FLAT_OFF_GROUP = 1  # a flat-scene row not kept: its casts include group 0 only (FlatScene.geomgroup)


@njit(cache=True, nogil=True)
def prepare(
    dirs_cam, rot, pnt, geom_xpos, geom_xmat, plane_ids, plane_size, solid_ids, solid_r, solid_aabb, cull,
    frustum, tan_half, pixel_grid, cutoff, geomid, dist, keep, ray_idx, sub_vec, flat_xpos, flat_xmat,
    last_keep, rows_type, rows_size, rows_aabb, rows_rbound, flat_type, flat_size, flat_aabb, flat_rbound,
    flat_body_geomnum, flat_group, to_full,
):  # fmt: skip
    """Set up one cast from the camera at `pnt` with rotation `rot` (rays `dirs_cam` in its frame).

    - The nearest plane hit per ray into geomid / dist (-1 / inf for none).
    - The solids whose bounding sphere meets the view frustum (`frustum` [4, 3]: inward unit normals of its
      sides in the camera frame) within `cutoff`, and that some ray may meet: indices into `solid_ids` into
      `keep`, their poses into flat_xpos / flat_xmat.
    - The rays that may meet a kept solid (its bounding sphere, then its bounding box `solid_aabb`, centre
      and half-sizes in the geom's frame) before their plane hit and the cutoff: ids into `ray_idx`, world
      directions into `sub_vec`.
    - When the kept set differs from `last_keep` (the rows now in the flat scene, then their count), the flat
      model's rows (type, size, bounding box and radius, from rows_*) are rewritten in `keep`'s order, its
      world body's geom count is cut to them, the rows after them go to a group no cast includes (mujoco 4.2's
      mj_multiRay visits every geom, whatever the count), and `to_full` maps its rows to model geom ids.
    Without `cull`, every solid is kept and every ray cast. Returns (number kept, number of rays to cast)."""
    n, n_planes = dirs_cam.shape[0], plane_ids.shape[0]
    # per plane: the camera in its frame, R^T (pnt - pos), and its axes in the camera frame, R^T R_cam
    local = np.empty((n_planes, 3))
    axes = np.empty((n_planes, 3, 3))
    for p in range(n_planes):
        _camera_in_frame(geom_xpos, geom_xmat, plane_ids[p], pnt, rot, local, axes, p)
    for i in range(n):
        dx, dy, dz = dirs_cam[i, 0], dirs_cam[i, 1], dirs_cam[i, 2]
        best, hit = np.inf, -1
        for p in range(n_planes):
            lv2 = axes[p, 2, 0] * dx + axes[p, 2, 1] * dy + axes[p, 2, 2] * dz
            if lv2 > -_MINVAL:  # parallel, or seen from behind: MuJoCo's planes are one-sided
                continue
            x = -local[p, 2] / lv2
            if x < 0 or x >= best:
                continue
            sx, sy = plane_size[p, 0], plane_size[p, 1]
            if (
                sx > 0
                and abs(local[p, 0] + x * (axes[p, 0, 0] * dx + axes[p, 0, 1] * dy + axes[p, 0, 2] * dz)) > sx
            ):
                continue
            if (
                sy > 0
                and abs(local[p, 1] + x * (axes[p, 1, 0] * dx + axes[p, 1, 1] * dy + axes[p, 1, 2] * dz)) > sy
            ):
                continue
            best, hit = x, plane_ids[p]
        geomid[i] = hit
        dist[i] = best
    m_solids = solid_ids.shape[0]
    cam_q = np.empty((m_solids, 3))  # kept solids' centres in the camera frame
    box_p = np.empty((m_solids, 3))  # the camera in each kept solid's box frame
    box_axes = np.empty((m_solids, 3, 3))  # the camera's axes in each kept solid's frame: R^T R_cam
    n_keep = 0
    for j in range(m_solids):
        g = solid_ids[j]
        r = solid_r[j]
        rel0, rel1, rel2 = geom_xpos[g, 0] - pnt[0], geom_xpos[g, 1] - pnt[1], geom_xpos[g, 2] - pnt[2]
        q0 = rot[0, 0] * rel0 + rot[1, 0] * rel1 + rot[2, 0] * rel2  # camera frame: R^T rel
        q1 = rot[0, 1] * rel0 + rot[1, 1] * rel1 + rot[2, 1] * rel2
        q2 = rot[0, 2] * rel0 + rot[1, 2] * rel1 + rot[2, 2] * rel2
        if cull:
            if rel0 * rel0 + rel1 * rel1 + rel2 * rel2 > (cutoff + r) ** 2:
                continue
            inside = True
            for f in range(frustum.shape[0]):
                if frustum[f, 0] * q0 + frustum[f, 1] * q1 + frustum[f, 2] * q2 < -r:
                    inside = False
                    break
            if not inside:
                continue
        keep[n_keep] = j
        cam_q[n_keep, 0], cam_q[n_keep, 1], cam_q[n_keep, 2] = q0, q1, q2
        _camera_in_frame(geom_xpos, geom_xmat, g, pnt, rot, box_p, box_axes, n_keep)
        for a in range(3):
            flat_xpos[n_keep, a] = geom_xpos[g, a]
            box_p[n_keep, a] -= solid_aabb[j, a]  # the box's centre in the geom's frame
        for a in range(9):
            flat_xmat[n_keep, a] = geom_xmat[g, a]
        n_keep += 1
    k = 0
    if not cull:
        for i in range(n):
            ray_idx[i] = i
            _world(rot, dirs_cam, i, sub_vec, i)
        _set_rows(keep, n_keep, solid_ids, last_keep, rows_type, rows_size, rows_aabb, rows_rbound, flat_type,
                  flat_size, flat_aabb, flat_rbound, flat_body_geomnum, flat_group, to_full)  # fmt: skip
        return n_keep, n
    flag = np.zeros(n, dtype=np.bool_)
    n_used = 0
    height, width = pixel_grid.shape[0], pixel_grid.shape[1]
    for s in range(n_keep):
        j = keep[s]
        q0, q1, q2, r = cam_q[s, 0], cam_q[s, 1], cam_q[s, 2], solid_r[j]
        r0, r1, c0, c1 = _sphere_rect(q0, q1, q2, r, tan_half, height, width)
        c = q0 * q0 + q1 * q1 + q2 * q2 - r * r
        used = False
        for row in range(r0, r1 + 1):
            for col in range(c0, c1 + 1):
                i = pixel_grid[row, col]
                if flag[i] and used:
                    continue
                dx, dy, dz = dirs_cam[i, 0], dirs_cam[i, 1], dirs_cam[i, 2]
                limit = min(dist[i], cutoff)
                if c > 0:  # the camera is outside the bounding sphere: the ray must enter it before `limit`
                    b = dx * q0 + dy * q1 + dz * q2
                    if b <= 0 or b * b < c or b - math.sqrt(b * b - c) > limit:
                        continue
                if _box_hit(dx, dy, dz, s, j, box_p, box_axes, solid_aabb, limit):
                    flag[i] = used = True
        if used:  # only the solids some ray may meet go to mj_multiRay: it tests every ray against each
            keep[n_used] = j
            for a in range(3):
                flat_xpos[n_used, a] = flat_xpos[s, a]
            for a in range(9):
                flat_xmat[n_used, a] = flat_xmat[s, a]
            n_used += 1
    _set_rows(keep, n_used, solid_ids, last_keep, rows_type, rows_size, rows_aabb, rows_rbound, flat_type,
              flat_size, flat_aabb, flat_rbound, flat_body_geomnum, flat_group, to_full)  # fmt: skip
    for i in range(n):
        if flag[i]:
            ray_idx[k] = i
            _world(rot, dirs_cam, i, sub_vec, k)
            k += 1
    return n_used, k


@njit(cache=True, nogil=True)
def _set_rows(keep, k, solid_ids, last_keep, rows_type, rows_size, rows_aabb, rows_rbound, flat_type,
              flat_size, flat_aabb, flat_rbound, flat_body_geomnum, flat_group, to_full):  # fmt: skip
    """Put the kept solids' rows first in the flat model when the kept set changed (see `prepare`)."""
    same = k == last_keep[-1]
    for s in range(k):
        same = same and keep[s] == last_keep[s]
    if same:
        return
    for s in range(k):
        j = keep[s]
        flat_type[s] = rows_type[j]
        flat_rbound[s] = rows_rbound[j]
        for a in range(3):
            flat_size[s, a] = rows_size[j, a]
        for a in range(6):
            flat_aabb[s, a] = rows_aabb[j, a]
        to_full[s] = solid_ids[j]
        flat_group[s] = 0
        last_keep[s] = j
    for s in range(k, solid_ids.shape[0]):  # the rest off (not the holder plane after them)
        flat_group[s] = FLAT_OFF_GROUP
    last_keep[-1] = k
    flat_body_geomnum[0] = k


@njit(cache=True, nogil=True)
def _camera_in_frame(geom_xpos, geom_xmat, g, pnt, rot, p_out, axes_out, row):
    """Geom g's frame R (row-major geom_xmat): the camera's position R^T (pnt - pos) into p_out[row] and its
    axes R^T R_cam into axes_out[row]."""
    for a in range(3):
        p_out[row, a] = (
            geom_xmat[g, a] * (pnt[0] - geom_xpos[g, 0])
            + geom_xmat[g, 3 + a] * (pnt[1] - geom_xpos[g, 1])
            + geom_xmat[g, 6 + a] * (pnt[2] - geom_xpos[g, 2])
        )
        for b in range(3):
            axes_out[row, a, b] = (
                geom_xmat[g, a] * rot[0, b]
                + geom_xmat[g, 3 + a] * rot[1, b]
                + geom_xmat[g, 6 + a] * rot[2, b]
            )


@njit(cache=True, nogil=True)
def _world(rot, dirs_cam, i, out, k):
    """out[k] = rot @ dirs_cam[i]: a ray's world direction."""
    dx, dy, dz = dirs_cam[i, 0], dirs_cam[i, 1], dirs_cam[i, 2]
    for a in range(3):
        out[k, a] = rot[a, 0] * dx + rot[a, 1] * dy + rot[a, 2] * dz


@njit(cache=True, nogil=True)
def _sphere_rect(q0, q1, q2, r, tan_half, height, width):
    """Pixel rows r0..r1 and columns c0..c1 whose centres' rays can meet the sphere at camera-frame q
    (the camera looks along -z; `tan_half` = tan(fovy/2)), one pixel wider each side; the whole image when
    the sphere reaches the camera's plane. The tangents from the camera bound x/-z and y/-z."""
    depth = -q2
    if depth <= r * (1.0 + 1e-9):
        return 0, height - 1, 0, width - 1
    half_x = tan_half * width / height
    lo_x, hi_x = _tangent_span(q0, depth, r)
    lo_y, hi_y = _tangent_span(q1, depth, r)
    c0 = math.ceil((lo_x / half_x + 1.0) * 0.5 * width - 0.5) - 1
    c1 = math.floor((hi_x / half_x + 1.0) * 0.5 * width - 0.5) + 1
    r0 = math.ceil((1.0 - hi_y / tan_half) * 0.5 * height - 0.5) - 1
    r1 = math.floor((1.0 - lo_y / tan_half) * 0.5 * height - 0.5) + 1
    return max(r0, 0), min(r1, height - 1), max(c0, 0), min(c1, width - 1)


@njit(cache=True, nogil=True)
def _tangent_span(offset, depth, r):
    """The range of offset'/depth' over a disc of radius r < depth centred at (offset, depth)."""
    centre = math.atan2(offset, depth)
    spread = math.asin(r / math.sqrt(offset * offset + depth * depth))
    return math.tan(centre - spread), math.tan(centre + spread)


@njit(cache=True, nogil=True)
def _box_hit(dx, dy, dz, s, j, box_p, box_axes, solid_aabb, limit) -> bool:
    """Whether the ray (camera-frame direction d) enters kept solid s's bounding box (the camera at box_p[s]
    and its axes box_axes[s] in the box's frame, half-sizes solid_aabb[j, 3:]) before `limit`; a margin of
    1e-9 m keeps grazing rays. Scalars and indices, not array views: a view per call costs more than the
    test."""
    t_in, t_out = 0.0, limit
    for a in range(3):
        lv = box_axes[s, a, 0] * dx + box_axes[s, a, 1] * dy + box_axes[s, a, 2] * dz
        h = solid_aabb[j, 3 + a] + 1e-9
        p = box_p[s, a]
        if abs(lv) < _MINVAL:
            if abs(p) > h:
                return False
            continue
        t1, t2 = (-h - p) / lv, (h - p) / lv
        if t1 > t2:
            t1, t2 = t2, t1
        t_in, t_out = max(t_in, t1), min(t_out, t2)
        if t_in > t_out:
            return False
    return True


@njit(cache=True, nogil=True)
def merge(ray_idx, k, sub_geom, sub_dist, sub_normal, to_full, max_distance, geomid, dist, normal):
    """Take each cast ray's solid hit where it is nearer than the plane's; then a hit beyond `max_distance`
    is open water (-1, inf)."""
    for r in range(k):
        g = sub_geom[r]
        i = ray_idx[r]
        if g >= 0 and sub_dist[r] < dist[i]:
            geomid[i] = to_full[g]
            dist[i] = sub_dist[r]
            for a in range(3):
                normal[i, a] = sub_normal[r, a]
    for i in range(geomid.shape[0]):
        if geomid[i] < 0 or dist[i] > max_distance:
            geomid[i] = -1
            dist[i] = np.inf


@njit(cache=True, nogil=True)
def shade(
    ray_idx, k, sub_geom, sub_dist, sub_normal, to_full, max_distance, geomid, dist, normal, dirs_cam,
    colour, plane_slot, plane_ids, tex_geom, tex_scale, tex_shift, tex_wh, tex_w, tex_offset, headlight, light_ids,
    fixed_towards, light_ambient, light_diffuse, clamp_lit, fog, eye_depth, neg_coef, water255, water_half,
    pnt, rot, geom_xpos, geom_xmat, light_xdir, noise, image,
):  # fmt: skip
    """uint8 pixels into `image` [n, 3]: colour [C, 3] (the texel on a textured plane) x lights, then the
    water: OpenGL's fog when `fog` holds (start, end), else exp(-c d) and backscatter (`neg_coef` = -(c,
    b)). A miss is the water colour. Lights, in `light_diffuse`'s column order: the headlight (along the camera's
    view), the directional lights `light_ids`, then `fixed_towards` (unit vectors towards the light). A
    plane's normal is its z axis (geom g = plane_ids[plane_slot[g]]; -1 for a solid), a solid's comes from
    `normal`.
    `noise` [3, n] (or [3, 0]) is added before the final clamp. It first merges the solids' hits (`merge`:
    its arguments come first), so that a render makes one call here."""
    merge(ray_idx, k, sub_geom, sub_dist, sub_normal, to_full, max_distance, geomid, dist, normal)
    f32 = np.float32
    n = geomid.shape[0]
    n_lights = light_diffuse.shape[1]
    towards = np.empty((n_lights, 3))
    s = 0
    if headlight:
        towards[0, 0], towards[0, 1], towards[0, 2] = rot[0, 2], rot[1, 2], rot[2, 2]
        s = 1
    for j in range(light_ids.shape[0]):
        for a in range(3):
            towards[s, a] = -light_xdir[light_ids[j], a]
        s += 1
    for j in range(fixed_towards.shape[0]):
        for a in range(3):
            towards[s, a] = fixed_towards[j, a]
        s += 1
    nl = np.empty(n_lights, dtype=np.float32)
    zero, one, top = f32(0.0), f32(1.0), f32(255.0)
    # the light factor per channel of each geom that is a plane (one normal for all its pixels)
    plane_lit = np.empty((plane_ids.shape[0], 3), dtype=np.float32)
    for p in range(plane_ids.shape[0]):
        g = plane_ids[p]
        _lights(geom_xmat[g, 2], geom_xmat[g, 5], geom_xmat[g, 8], towards, nl, light_ambient, light_diffuse,
                plane_lit, p)  # fmt: skip
    # texture maps from camera-frame rays: (u, v) = M (d dist) + O, M = (R[:, :2] scale)^T R_cam,
    # O = (R[:, :2] scale)^T (pnt - pos) + shift
    n_tex = tex_geom.shape[0]
    tex_m = np.empty((n_tex, 2, 3))
    tex_o = np.empty((n_tex, 2))
    for t in range(n_tex):
        g = tex_geom[t]
        for a in range(2):
            o = 0.0
            for b in range(3):
                o += (pnt[b] - geom_xpos[g, b]) * (geom_xmat[g, 3 * b + a] * tex_scale[t, a])
                tex_m[t, a, b] = (
                    geom_xmat[g, a] * rot[0, b]
                    + geom_xmat[g, 3 + a] * rot[1, b]
                    + geom_xmat[g, 6 + a] * rot[2, b]
                ) * tex_scale[t, a]
            tex_o[t, a] = o + tex_shift[t, a]
    lit = np.empty((1, 3), dtype=np.float32)
    use_fog = fog.shape[0] == 2
    fog_end = f32(fog[1]) if use_fog else f32(0.0)
    fog_scale = f32(-1.0 / (fog[1] - fog[0])) if use_fog else f32(0.0)
    has_noise = noise.shape[1] == n
    w0, w1, w2 = water255[0], water255[1], water255[2]
    h0, h1, h2 = water_half[0], water_half[1], water_half[2]
    for i in range(n):
        g = geomid[i]
        if g < 0:
            r, gr, b = h0, h1, h2
        else:
            d32 = f32(dist[i])
            d = np.float64(d32)
            col = g
            for t in range(n_tex):
                if tex_geom[t] != g:
                    continue
                texel = tex_offset[t]
                for a in range(2):
                    u = (
                        tex_m[t, a, 0] * dirs_cam[i, 0]
                        + tex_m[t, a, 1] * dirs_cam[i, 1]
                        + tex_m[t, a, 2] * dirs_cam[i, 2]
                    )
                    u = u * d + tex_o[t, a]
                    u = min((u - np.floor(u)) * tex_wh[t, a], tex_wh[t, a] - 1.0)
                    texel += np.int64(u) * (tex_w[t] if a == 1 else 1)
                col = texel
                break
            slot = plane_slot[g]
            if slot < 0:
                _lights(
                    normal[i, 0],
                    normal[i, 1],
                    normal[i, 2],
                    towards,
                    nl,
                    light_ambient,
                    light_diffuse,
                    lit,
                    0,
                )
                l0, l1, l2 = lit[0, 0], lit[0, 1], lit[0, 2]
            else:
                l0, l1, l2 = plane_lit[slot, 0], plane_lit[slot, 1], plane_lit[slot, 2]
            r, gr, b = colour[col, 0] * l0, colour[col, 1] * l1, colour[col, 2] * l2
            if clamp_lit:
                r, gr, b = min(r, top), min(gr, top), min(b, top)
            if use_fog:
                f = (d32 * eye_depth[i] - fog_end) * fog_scale
                f = min(max(f, zero), one)
                r, gr, b = (r - w0) * f + h0, (gr - w1) * f + h1, (b - w2) * f + h2
            else:
                r = r * f32(math.exp(neg_coef[0] * d32)) - f32(math.exp(neg_coef[3] * d32)) * w0 + h0
                gr = gr * f32(math.exp(neg_coef[1] * d32)) - f32(math.exp(neg_coef[4] * d32)) * w1 + h1
                b = b * f32(math.exp(neg_coef[2] * d32)) - f32(math.exp(neg_coef[5] * d32)) * w2 + h2
        if has_noise:
            r, gr, b = max(r + noise[0, i], zero), max(gr + noise[1, i], zero), max(b + noise[2, i], zero)
        image[i, 0] = np.uint8(min(r, top))
        image[i, 1] = np.uint8(min(gr, top))
        image[i, 2] = np.uint8(min(b, top))


@njit(cache=True, nogil=True)
def _lights(n0, n1, n2, towards, nl, light_ambient, light_diffuse, out, row):
    """out[row] = per channel, sum over lights of diffuse x max(0, n . towards), plus ambient (float32)."""
    f32 = np.float32
    for j in range(towards.shape[0]):
        nl[j] = max(f32(n0 * towards[j, 0] + n1 * towards[j, 1] + n2 * towards[j, 2]), f32(0.0))
    for c in range(3):
        acc = f32(0.0)
        for j in range(towards.shape[0]):
            acc += light_diffuse[c, j] * nl[j]
        out[row, c] = acc + light_ambient[c]
