"""`mitsuba`: Mitsuba 3 path tracing of the scene the `cycles` renderer traces (renderers/cycles.py
`path_traced`), its counterpart (docs/mitsuba.md): the same expectation wherever Cycles' BSDFs are the
slides' models, and the slides' models exactly where Cycles only approximates them (Phong's lobe, not a
Beckmann Glossy BSDF).

The scene is renderers/mitsuba.py's (analytic spheres, rectangles, the camera, the lights holding pi I_L), a
polygon mesh's shading normal Blender's smooth vertex normals interpolated, whatever its material's shading
(S13-S15), as Cycles shades the shade_smooth meshes of addon/blender_mesh.py;
the path is a wavefront loop over Dr.Jit arrays, as Cycles' settings for `depth` make it
(cycles_settings.derived_settings: max_bounces = depth, no Russian roulette here):
- at every vertex, the ambient emission I_a k_a O_d x ambient occlusion (one cosine-weighted ray of reach
  AO_DISTANCE about the normal facing the ray, any object occluding: Cycles' AO node) plus k_i, seen by
  every ray but one that left a diffuse term's bounce (nodes/bsdf.py, Ambient.OCCLUDED);
- at vertices 0 .. depth, next-event estimation to every light through a shadow ray (`scene.ray_test`), the
  light as Cycles' light node trees make it (mitsuba.light_radiance: no 1 / d^2, f_at, Warn's (-L.D)^p);
  then one lobe sampled: a term's Mitsuba BSDF (its model's `mitsuba`), weighted by the one-sample mixture
  f / sum(share pdf) over the surface's smooth lobes as Cycles weights its closures, or k_r's perfect
  mirror or k_t's perfect refraction at ior (no Fresnel; none on total internal reflection: Cycles'
  Glossy and Refraction BSDFs at roughness 0), weighted k / share;
- the vertex after the last bounce adds its emission only, as Cycles does where a ray beyond its last
  bounce lands.

Pixels: one sample at the pixel's centre, more uniform over the pixel (Cycles' box filter); the film is
premultiplied by the share of camera rays that hit, the depth pass is the pixel centre's (as Cycles'), and
fog (S8) and saturation (S11) are the post step of renderers/film.py. Samples come from Mitsuba's `independent`
sampler, seeded. A render is `spp` samples, or by default stopped by noise: two independent halves
(seeds 2r, 2r + 1), rounds doubling their samples, until the mean's RMSE, rmse(a, b) / 2, reaches `rmse`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..core.camera import frame
from ..core.illumination import AO_DISTANCE
from ..core.reference import polygon_mesh
from ..core.scene import Scene
from . import cycles_settings
from .film import noise_of_mean, post_process
from .mitsuba import LLVM, corner_angle_normals, libllvm, light_radiance, load, object_colour, scene_dict, terms
from .registry import conflict, mitsuba_limits, refuse
from .result import Result

LANES = 1 << 19  # samples traced at once: a pass of the wavefront, its memory bounded
FAR = 1.0e10  # the depth pass where the pixel centre misses (Cycles' value there)
TERMINATOR = 0.1  # Blender's Object.shadow_terminator_geometry_offset, which the builds leave at its default
# Rounds stopped by noise: PILOT_SAMPLES a half, doubling, to Cycles' most a half and round
ROUNDS = int(np.log2(cycles_settings.MAX_SAMPLES // cycles_settings.PILOT_SAMPLES)) + 1
NEEDS_LLVM = (
    "the path-traced `mitsuba` needs Mitsuba's vectorised variant llvm_ad_rgb, which needs libLLVM 19"
    " (docs/mitsuba.md: `make mitsuba` installs it)"
)


@dataclass(frozen=True)
class Lobe:
    """One way a surface scatters: a term's Mitsuba BSDF, or (bsdf None) k_r's mirror or k_t's refraction."""

    kind: str  # "diffuse" (a diffuse term: the ray it leaves on sees no ambient), "glossy", "mirror", "refraction"
    share: float  # the chance it is the lobe sampled at a bounce
    bsdf: object = None
    weight: float = 0.0  # k_r or k_t


@dataclass(frozen=True)
class Surface:
    """An object's material as the path tracer reads it."""

    lobes: tuple[Lobe, ...]
    ambient: object  # Mitsuba texture of I_a k_a O_d (the checker's), or None where off or zero
    intrinsic: float  # k_i, or 0 where off
    ior: float


def surface(mi, desc: Scene, ob) -> Surface:
    """The lobes of `ob`'s material that reflect anything, their shares by strength (k times the colour's
    mean), its ambient emission and k_i, as nodes/bsdf.py builds them for Cycles."""
    m, o = desc.materials[ob.material], desc.options
    od = max(np.mean(m.Od), np.mean(m.Od2)) if m.checker > 0 else np.mean(m.Od)
    strength = {"diffuse": m.kd * od, "specular": m.ks * np.mean(m.Os)}
    kinds = {"diffuse": "diffuse", "specular": "glossy"}
    found = [Lobe(kinds[model.term], strength[model.term], bsdf) for model, bsdf in terms(mi, desc, ob)]
    found += [Lobe(kind, k, None, k) for kind, k in (("mirror", m.kr), ("refraction", m.kt))]
    found = [lobe for lobe in found if lobe.share > 0.0]
    total = sum(lobe.share for lobe in found)
    lobes = tuple(replace(lobe, share=lobe.share / total) for lobe in found)
    ambient = None
    if o.ambient and m.ka > 0.0 and max(desc.ambient) > 0.0:
        ambient = mi.load_dict(object_colour(mi, ob, m, m.ka * np.asarray(desc.ambient, float)))
    return Surface(lobes, ambient, m.ki if o.intrinsic else 0.0, m.ior)


class Tracer:
    """The Mitsuba scene of `desc` and its path tracer with `depth` bounces (Cycles' max_bounces)."""

    def __init__(self, mi, desc: Scene, depth: int):
        import drjit as dr

        self.mi, self.dr, self.desc = mi, dr, desc
        self.scene = mi.load_dict(scene_dict(mi, desc, corner_angle_normals))  # Cycles' smooth normals
        shapes = {s.id(): s for s in self.scene.shapes()}
        self.shapes = [mi.ShapePtr(shapes[f"object{k}"]) for k in range(len(desc.objects))]
        emitters = {e.id(): e for e in self.scene.emitters()}
        self.emitters = [emitters[f"light{k}"] for k in range(len(desc.lights))]
        self.surfaces = [surface(mi, desc, ob) for ob in desc.objects]
        self.bounces = cycles_settings.derived_settings(desc, depth, 1)["max_bounces"]
        self.corners = {}  # per mesh object, each triangle's corners' positions and Blender normals
        for j, ob in enumerate(desc.objects):
            if ob.shape == "mesh":
                poly = polygon_mesh(ob)
                tris = poly.triangles[0]
                data = (poly.verts, corner_angle_normals(poly))
                self.corners[j] = [[mi.Float(np.ravel(x[tris[:, c]])) for c in range(3)] for x in data]
        self.ctx = mi.BSDFContext()

    def render(self, spp: int, seed: int):
        """The raw film (H, W, 4) of `spp` samples a pixel, premultiplied, before the post step."""
        w, h = self.desc.camera.resolution
        per_pass = max(1, min(spp, LANES // (w * h)))
        colour, hits, done, k = np.zeros((w * h, 3)), np.zeros(w * h), 0, 0
        while done < spp:
            n = min(per_pass, spp - done)
            c, hit = self.trace(n, spp == 1, seed * 4096 + k)
            colour += c.reshape(w * h, n, 3).sum(1)
            hits += hit.reshape(w * h, n).sum(1)
            done, k = done + n, k + 1
        return (np.concatenate([colour, hits[:, None]], axis=1) / spp).reshape(h, w, 4)

    def depth(self):
        """The depth pass (H, W, 1), as Cycles': the view depth of each pixel centre's hit, FAR where it
        misses."""
        mi, dr = self.mi, self.dr
        si = self.scene.ray_intersect(self.camera_rays(1, None))
        loc, _, forward = frame(self.desc.camera)
        z = dr.select(si.is_valid(), dr.dot(si.p - mi.ScalarPoint3f(loc), mi.ScalarVector3f(forward)), FAR)
        w, h = self.desc.camera.resolution
        return np.asarray(z, float).reshape(h, w, 1)

    def camera_rays(self, n: int, sampler):
        """`n` rays a pixel, lane = pixel x n + sample: uniform over the pixel, or its centre (no sampler)."""
        mi, dr = self.mi, self.dr
        w, h = self.desc.camera.resolution
        pixel = dr.arange(mi.UInt32, w * h * n) // n
        offset = mi.Point2f(0.5) if sampler is None else sampler.next_2d()
        film = (mi.Point2f(mi.Float(pixel % w), mi.Float(pixel // w)) + offset) / mi.ScalarVector2f(w, h)
        return self.scene.sensors()[0].sample_ray(0.0, 0.5, film, mi.Point2f(0.5))[0]

    def trace(self, n: int, centre: bool, seed: int):
        """`n` paths a pixel (lane = pixel x n + sample): their colour (lanes, 3) and whether each hit."""
        mi, dr = self.mi, self.dr
        w, h = self.desc.camera.resolution
        sampler = mi.load_dict({"type": "independent"})
        sampler.seed(seed, w * h * n)
        si = self.scene.ray_intersect(self.camera_rays(n, None if centre else sampler))
        hit = si.is_valid()
        L, beta, active, diffuse = mi.Color3f(0.0), mi.Color3f(1.0), mi.Bool(hit), mi.Bool(False)
        for bounce in range(self.bounces + 2):
            active &= si.is_valid()
            L += beta * self.emission(si, active & ~diffuse, sampler)
            if bounce > self.bounces:  # beyond the last bounce: its emission only
                break
            L += beta * self.direct(si, active)
            weight, wo, diffuse = self.scatter(si, active, sampler)
            beta *= weight
            active &= (weight.x > 0.0) | (weight.y > 0.0) | (weight.z > 0.0)
            si = self.scene.ray_intersect(si.spawn_ray(si.to_world(wo)), active)
            sampler.schedule_state()
            dr.eval(L, beta, active, diffuse, si)
        return np.asarray(L, float).T, np.asarray(hit, float)

    def on(self, si, j: int, mask):
        return mask & (si.shape == self.shapes[j])

    def emission(self, si, seen, sampler):
        """I_a k_a O_d x ambient occlusion + k_i where `seen` (module doc)."""
        mi, dr = self.mi, self.dr
        glowing = [j for j, s in enumerate(self.surfaces) if s.ambient is not None]
        total = mi.Color3f(0.0)
        if glowing:
            wanted = mi.Bool(False)
            for j in glowing:
                wanted |= self.on(si, j, seen)
            d = mi.warp.square_to_cosine_hemisphere(sampler.next_2d())
            d.z = dr.select(mi.Frame3f.cos_theta(si.wi) < 0.0, -d.z, d.z)  # about the normal facing the ray
            ray = si.spawn_ray(si.to_world(d))
            ray.maxt = AO_DISTANCE
            open_sky = wanted & ~self.scene.ray_test(ray, wanted)
            for j in glowing:
                on = self.on(si, j, open_sky)
                total += dr.select(on, self.surfaces[j].ambient.eval(si, on), 0.0)
        for j, s in enumerate(self.surfaces):
            if s.intrinsic > 0.0:
                total += dr.select(self.on(si, j, seen), s.intrinsic, 0.0)
        return total

    def direct(self, si, active):
        """Next-event estimation: sum over lights and smooth lobes of f cos x the light's radiance, where a
        shadow ray reaches the light."""
        mi, dr = self.mi, self.dr
        total = mi.Color3f(0.0)
        for k, emitter in enumerate(self.emitters):
            ds, radiance = light_radiance(mi, self.desc, k, emitter, si, active)
            wo = si.to_local(ds.d)
            f = mi.Color3f(0.0)
            for j, s in enumerate(self.surfaces):
                on = self.on(si, j, active)
                for lobe in s.lobes:
                    if lobe.bsdf is not None:
                        f += dr.select(on, lobe.bsdf.eval(self.ctx, si, wo, on), 0.0)
            value = f * radiance
            lit = active & ((value.x > 0.0) | (value.y > 0.0) | (value.z > 0.0))
            start = mi.SurfaceInteraction3f(si)
            for j in self.corners:
                start.p += self.terminator_offset(si, ds.d, j, self.on(si, j, lit))
            lit &= ~self.scene.ray_test(start.spawn_ray_to(ds.p), lit)
            total += dr.select(lit, value, 0.0)
        return total

    def terminator_offset(self, si, L, j: int, on):
        """Where Cycles starts a shadow ray towards L from a smooth triangle of mesh j (its light/sample.h,
        shadow_ray_offset, after Hanika's "Hacking the shadow terminator", 2021): lifted from the triangle
        towards the smooth surface its vertex normals describe, where the triangle all but faces away from
        the light (N_g.L under TERMINATOR, blended in); 0 elsewhere and off `on`."""
        mi, dr = self.mi, self.dr
        V, N = ([dr.gather(mi.Vector3f, x, si.prim_index, on) for x in corners] for corners in self.corners[j])
        b = [1.0 - si.uv.x - si.uv.y, si.uv.x, si.uv.y]
        P = V[0] * b[0] + V[1] * b[1] + V[2] * b[2]
        n = N[0] * b[0] + N[1] * b[1] + N[2] * b[2]
        facing = dr.select(dr.dot(si.n, si.to_world(si.wi)) < 0.0, -1.0, 1.0)  # both normals face the ray
        Ng, Ns = si.n * facing, si.sh_frame.n * facing
        NL = dr.dot(Ns, L)
        Ng = dr.select(NL < 0.0, -Ng, Ng)
        NL, NgL = dr.abs(NL), dr.dot(Ng, L)
        amount = dr.select(NL < TERMINATOR, 2.0 - (NgL + NL) / TERMINATOR, 1.0 - NgL / TERMINATOR)
        amount = dr.clip(amount, 0.0, 1.0)
        # the parabola through the corners' tangent planes, bounded by their local linear envelope
        a, c = dr.dot(N[2] - N[0], V[0] - V[2]), dr.dot(N[1] - N[0], V[1] - V[0])
        bb = dr.dot(N[2] - N[1], V[1] - V[2])
        u, v = b[0], b[1]
        h = a * u * (u - 1.0) + (a + bb + c) * u * v + bb * v * (v - 1.0)
        outward = dr.dot(n, Ng) > 0.0
        sign = dr.select(outward, 1.0, -1.0)
        reach = []
        for i in range(3):
            others = [V[k] - V[i] for k in range(3) if k != i]
            edge = dr.maximum(dr.maximum(dr.dot(others[0], N[i]) * sign, dr.dot(others[1], N[i]) * sign), 0.0)
            reach.append(dr.maximum(dr.dot(V[i] - P, N[i]) * sign + edge, 0.0))
        least = dr.minimum(dr.minimum(reach[0], reach[1]), reach[2])
        h = dr.select(outward, dr.maximum(least, h * 0.5), dr.minimum(-least, h * 0.5))
        return dr.select(on & (amount > 0.0), n * h * amount, 0.0)

    def scatter(self, si, active, sampler):
        """One lobe sampled per path: (the throughput's factor, the new direction in the local frame,
        whether a diffuse term sent it)."""
        mi, dr = self.mi, self.dr
        pick_u, u1, u2 = sampler.next_1d(), sampler.next_1d(), sampler.next_2d()
        weight, wo, diffuse = mi.Color3f(0.0), mi.Vector3f(0.0, 0.0, 1.0), mi.Bool(False)
        wi = si.wi
        for j, s in enumerate(self.surfaces):
            on, low, smooth = self.on(si, j, active), 0.0, mi.Bool(False)
            for i, lobe in enumerate(s.lobes):
                high = low + lobe.share if i + 1 < len(s.lobes) else 2.0  # the last takes the rounding's rest
                pick = on & (pick_u >= low) & (pick_u < high)
                low = high
                if lobe.bsdf is not None:  # a failed draw (pdf 0) carries nothing, as in Mitsuba's integrators
                    bs, _ = lobe.bsdf.sample(self.ctx, si, u1, u2, pick)
                    wo, smooth = dr.select(pick, bs.wo, wo), smooth | (pick & (bs.pdf > 0.0))
                    diffuse |= pick & (lobe.kind == "diffuse")
                    continue
                if lobe.kind == "mirror":
                    d, ok = mi.Vector3f(-wi.x, -wi.y, wi.z), mi.Bool(True)
                else:  # Snell's law at ior (eta = n_from / n_to), none past the critical angle
                    eta = dr.select(wi.z > 0.0, 1.0 / s.ior, s.ior)
                    sin2 = dr.square(eta) * (1.0 - dr.square(wi.z))
                    cos_t = dr.sqrt(dr.maximum(1.0 - sin2, 0.0))
                    d, ok = mi.Vector3f(-eta * wi.x, -eta * wi.y, dr.select(wi.z > 0.0, -cos_t, cos_t)), sin2 <= 1.0
                wo = dr.select(pick, d, wo)
                weight = dr.select(pick & ok, lobe.weight / lobe.share, weight)
            if not any(lobe.bsdf is not None for lobe in s.lobes):
                continue
            f, pdf = mi.Color3f(0.0), mi.Float(0.0)
            for lobe in s.lobes:
                if lobe.bsdf is not None:
                    value, p = lobe.bsdf.eval_pdf(self.ctx, si, wo, smooth)
                    f, pdf = f + value, pdf + lobe.share * p
            weight = dr.select(smooth & (pdf > 0.0), f / dr.maximum(pdf, 1e-30), weight)
        return weight, wo, diffuse


def path_traced(desc: Scene, spp: int | None = None, depth: int = 4, rmse: float | None = None, seed: int = 0):
    """`mitsuba` (module doc): `spp` samples a pixel (seeded by `seed`), or stopped by noise at RMSE `rmse`
    (default cycles_settings.TARGET_RMSE, as `cycles`)."""
    refuse(conflict([k for k, v in (("spp", spp), ("rmse", rmse)) if v is not None]))
    refuse(mitsuba_limits(desc) or (None if libllvm() else NEEDS_LLVM))
    start = time.perf_counter()
    mi = load(LLVM)
    tracer = Tracer(mi, desc, depth)
    built = time.perf_counter() - start
    start = time.perf_counter()
    record = {"engine": "Mitsuba 3", "mitsuba": mi.__version__, "variant": mi.variant(), "max_bounces": tracer.bounces}
    record |= {"shadows": True, "ambient": "occluded", "ao_distance": AO_DISTANCE, "russian_roulette": False}
    record["pixel_filter"] = "box over the pixel (one sample: its centre)"
    z = tracer.depth()
    if spp is not None:
        raw = tracer.render(spp, seed)
        record |= {"spp": spp, "seed": seed}
    else:
        raw, sampling = until_noise(tracer, desc, z, rmse or cycles_settings.TARGET_RMSE)
        record |= {"spp": sampling["samples_mean"], "sampling": sampling}
    rgba = post_process(raw, z, desc).astype(np.float32)
    seconds = {"build": built, "render": time.perf_counter() - start}
    return Result(rgba, desc, seconds, record, {"Depth": z.astype(np.float32)})


def until_noise(tracer: Tracer, desc: Scene, depth, target: float):
    """Rounds of two independent halves (seeds 2r, 2r + 1) of PILOT_SAMPLES x 2^r samples, merged by their
    samples, until the mean's RMSE, rmse(a, b) / 2 of the merged halves (renderers/film.py), is at most
    `target`, or ROUNDS have run (the post step from the depth pass `depth`). Returns the raw mean film and
    the sampling record."""
    sums, samples, rounds = [0.0, 0.0], 0, []
    for r in range(ROUNDS):
        spp, begun = cycles_settings.PILOT_SAMPLES << r, time.perf_counter()
        for h in (0, 1):
            sums[h] = sums[h] + spp * tracer.render(spp, 2 * r + h)
        samples += spp
        estimate = noise_of_mean(sums[0] / samples, sums[1] / samples, depth, desc)
        rounds.append({"spp": spp, "seeds": [2 * r, 2 * r + 1], "merged_rmse_estimate": estimate})
        rounds[-1]["seconds"] = time.perf_counter() - begun
        if estimate <= target:
            break
    sampling = {
        "stopped_by": "noise",
        "target_rmse": target,
        "rmse_estimate": estimate,
        "reached": estimate <= target,
        "estimate": "rmse(a, b) / 2 of two independent halves a, b (docs/cycles.md, Stopped by noise)",
        "samples_mean": 2 * samples,  # every pixel's (Cycles' key: its mean), both halves, every round
        "rounds": rounds,
    }
    return (sums[0] + sums[1]) / (2.0 * samples), sampling
