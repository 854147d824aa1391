"""`auv-ocean`: write the synthetic ROMS file, describe ROMS files, probe a current value.

    auv-ocean synth OUT.nc [--seed S] [--days D]
    auv-ocean info FILE... [--json]
    auv-ocean probe FILE... --lon X --lat Y --depth Z --time T

Bad input: one line on stderr naming the file and the problem, exit code 2, no traceback, no partial file.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings

import numpy as np

from auv_torchrl.errors import AUVTorchRLError


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="auv-ocean", description="ROMS ocean currents for auv-torchrl")
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("synth", help="write a synthetic ROMS history file of the letter's region")
    s.add_argument("out", help="output .nc path (written atomically)")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--days", type=float, default=2.0, help="length in days (hourly snapshots)")
    i = sub.add_parser("info", help="dims, time span, extent, depths and speed statistics")
    i.add_argument("files", nargs="+")
    i.add_argument("--json", action="store_true", help="print one JSON object")
    q = sub.add_parser("probe", help="velocity at one point on the native grid, as JSON")
    q.add_argument("files", nargs="+")
    q.add_argument("--lon", type=float, required=True)
    q.add_argument("--lat", type=float, required=True)
    q.add_argument("--depth", type=float, required=True, help="metres below mean sea level (positive down)")
    q.add_argument("--time", required=True, help="ISO-8601, or seconds since the file's time reference")
    q.add_argument("--time-outside", default="error", choices=("error", "clamp", "periodic"))
    q.add_argument("--bottom", default="log", choices=("log", "constant"))
    return p


def info(files) -> dict:
    import cftime

    from auv_torchrl.ocean.reader import RomsData

    r = RomsData(files)
    try:
        t0, t1 = r.span
        iso = [
            cftime.num2date(t, "seconds since " + r.time_units.split("since", 1)[1].strip(), r.calendar)
            for t in (t0, t1)
        ]
        speeds, ws = [], []
        for it in range(r.time.size):
            ue, vn, w, _ = r.snapshot(it)
            speeds.append(np.hypot(ue, vn)[:, r.mask])
            ws.append(w[:, r.mask])
        sp, w = np.concatenate(speeds, axis=None), np.concatenate(ws, axis=None)
        zr = r.z_rho(0)[:, r.mask]
        return {
            "files": [str(p) for p in r.paths],
            "dims": {
                "ocean_time": int(r.time.size),
                "s_rho": r.n,
                "eta_rho": r.h.shape[0],
                "xi_rho": r.h.shape[1],
            },
            "time": {
                "start": str(iso[0]),
                "end": str(iso[1]),
                "start_s": t0,
                "end_s": t1,
                "units": r.time_units,
                "step_s": float(np.median(np.diff(r.time))) if r.time.size > 1 else 0.0,
            },
            "lon": [float(r.lon.min()), float(r.lon.max())],
            "lat": [float(r.lat.min()), float(r.lat.max())],
            "depth": {
                "min": float(r.h[r.mask].min()),
                "mean": float(r.h[r.mask].mean()),
                "max": float(r.h[r.mask].max()),
                "deepest_rho_level": float(-zr.min()),
                "wet_fraction": float(r.mask.mean()),
            },
            "speed": {"mean": float(sp.mean()), "p95": float(np.percentile(sp, 95)), "max": float(sp.max())},
            "w": {"min": float(w.min()), "max": float(w.max())},
            "has_w": r.has_w,
            "s_coordinate": {"Vtransform": r.vtransform, "hc": r.hc},
        }
    finally:
        r.close()


def probe(files, lon, lat, depth, time, time_outside="error", bottom="log") -> dict:
    from auv_torchrl.ocean.reader import RomsData

    r = RomsData(files, time_outside=time_outside, bottom=bottom)
    try:
        v = r.sample(time, lon, lat, depth=depth)[0]
    finally:
        r.close()
    return {"u_east": float(v[0]), "v_north": float(v[1]), "w_up": float(v[2])}


def _print_info(d: dict) -> None:
    print("files:    " + ", ".join(d["files"]))
    print("dims:     " + ", ".join(f"{k}={v}" for k, v in d["dims"].items()))
    t = d["time"]
    print(f"time:     {t['start']} .. {t['end']} (step {t['step_s']:.0f} s; {t['units']})")
    print(f"lon:      {d['lon'][0]:.4f} .. {d['lon'][1]:.4f} E")
    print(f"lat:      {d['lat'][0]:.4f} .. {d['lat'][1]:.4f} N")
    dp = d["depth"]
    print(
        f"depth:    {dp['min']:.2f} .. {dp['max']:.2f} m (mean {dp['mean']:.2f}, wet {100 * dp['wet_fraction']:.1f}%)"
    )
    s = d["speed"]
    print(
        f"speed:    mean {s['mean']:.3f}, p95 {s['p95']:.3f}, max {s['max']:.3f} m/s (horizontal, rho points)"
    )
    print(
        f"w:        {d['w']['min']:.5f} .. {d['w']['max']:.5f} m/s"
        + ("" if d["has_w"] else " (no w in file)")
    )


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            if args.cmd == "synth":
                from auv_torchrl.ocean.synth import write

                if not args.days > 0:
                    raise ValueError(f"--days must be > 0, got {args.days}")
                out = write(args.out, seed=args.seed, days=args.days)
                print(f"wrote {out}")
            elif args.cmd == "info":
                d = info(args.files)
                print(json.dumps(d)) if args.json else _print_info(d)
            else:
                print(
                    json.dumps(
                        probe(
                            args.files,
                            args.lon,
                            args.lat,
                            args.depth,
                            args.time,
                            args.time_outside,
                            args.bottom,
                        )
                    )
                )
    except (AUVTorchRLError, ValueError, OSError) as e:
        print(f"auv-ocean: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
