"""``python -m rover_mdo study STUDY.toml --scheduler ADDRESS``: a design study with its
optimization spread over a Dask cluster (``rover_mdo.distributed.run_study``)."""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

_UNITS = (("_w", "W"), ("_kg", "kg"), ("_m", "m"))


def _quantity(name: str, value: float) -> str:
    """``power_margin_w`` and 2.52 as ``power margin 2.520 W``."""
    for suffix, unit in _UNITS:
        if name.endswith(suffix):
            return f"{name[: -len(suffix)].replace('_', ' ')} {value:.4g} {unit}"
    return f"{name.replace('_', ' ')} {value:.4g}"


def _design_line(d: dict, objectives) -> str:
    """A design of ``summary.json``: its wheel, then the study's own objectives."""
    wheel = f"r {d['radius_m']:6.4f} m  b {d['width_m']:6.4f} m  b/(2r) {d['aspect_ratio']:5.3f}"
    return "  ".join([wheel] + [_quantity(o, d[o]) for o in objectives])


def _study(args) -> int:
    import rover_mdo
    from rover_mdo import distributed

    try:
        study = rover_mdo.Study(args.file, quick=args.quick) if args.file else rover_mdo.Study(quick=args.quick)
    except (ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    from dask.distributed import Client, LocalCluster

    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.local_workers, threads_per_worker=1)
        client = Client(cluster)
    workers = len(client.scheduler_info().get("workers", {}))
    print(f"{study.name}: {study.pop_size} x {study.n_gen} designs ({study.fidelity}) on {workers} Dask workers")
    t0 = time.perf_counter()

    def progress(opt):
        if not args.quiet:
            print(f"  generation {opt.generation}/{opt.n_gen}  {time.perf_counter() - t0:8.1f} s", flush=True)

    try:
        summary = distributed.run_study(
            study,
            client,
            out=args.out,
            chunk_size=args.chunk_size,
            callback=progress,
            resume=args.resume,
            compare=not args.no_compare,
        )
    except (ValueError, OSError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    for name in ("initial", "chosen"):
        d = summary.get(name)
        if d and "radius_m" in d and "infeasible" not in d:
            print(f"  {name:<10} " + _design_line(d, summary["objectives"]))
    if summary.get("infeasible"):
        print(f"  no feasible design: {summary['infeasible']}")
    print(f"  front: {summary['front_size']} designs")
    for t in summary.get("timings_s", []):
        print(f"  {t['stage']:<34} {t['wall_s']:8.3f} s")
    out = args.out or study.out_dir
    print(f"  wrote {out} (report {pathlib.Path(out) / 'report.html'})")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m rover_mdo", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("study", help="run a design study with its optimization on a Dask cluster")
    s.add_argument("file", nargs="?", help="study file (TOML); the embedded default when left out")
    s.add_argument("--scheduler", help="address of a Dask scheduler (tcp://HOST:8786); default a LocalCluster")
    s.add_argument("--local-workers", type=int, default=2, help="workers of the LocalCluster without --scheduler")
    s.add_argument("--out", help="output directory (default: the study's out_dir; with --quick its folder quick)")
    s.add_argument("--quick", action="store_true", help="the smoke-run reductions of `rover-mdo study --quick`")
    s.add_argument("--chunk-size", type=int, help="designs per Dask task (default: two tasks per worker thread)")
    s.add_argument("--resume", action="store_true", help="continue the optimization from OUT/checkpoint.json")
    s.add_argument("--no-compare", action="store_true", help="skip the other formulation and the seed's wheels under both")
    s.add_argument("--quiet", action="store_true", help="no progress lines")
    args = p.parse_args(argv)
    if args.command == "study":
        return _study(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
