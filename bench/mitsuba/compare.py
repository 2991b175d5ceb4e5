#!/usr/bin/env python3
"""lancer against Mitsuba 3 on the classic Cornell box (scenes/cornell-box.toml), side by side.

In one run, on the same machine: renders the scene with lancer and with Mitsuba 3 (cornell-box.xml,
the same scene) at 16, 64, 256 and 1024 spp, times every render, measures each image's RMSE against
a long reference of its own renderer, and reports the time each needs for equal error.

    python3 bench/mitsuba/compare.py --clear-jit-cache --repeat 2     # from the repository root
    python3 bench/mitsuba/compare.py --reuse-refs --sampler multijitter --tag _multijitter

Method (see README.md):
- lancer: `lancer render scenes/cornell-box.toml --spp N -o out/lancer_N.exr --stats-json ...`, a
  fresh process per render; its time is the render time of the stats JSON ("seconds"), the wall
  time of the whole process (start, load, render, EXR write) and its CPU time are shown beside it.
- Mitsuba: `mi.render(scene, spp=N)` in this process, timed until the image is in a numpy array
  (wall and process CPU time). Each N is rendered once more first: that "first call" includes
  whatever JIT compilation the spp needs; the very first call of the process compiles the path
  tracer (from an empty kernel cache with --clear-jit-cache).
- Renders alternate (lancer N, Mitsuba N, next N); with --repeat R the whole series runs R times
  and each time is the fastest of the R (the other engineer's builds share the 2 cores).
- References: each renderer's own, two halves of --ref-spp / 2 with other seeds (Mitsuba's with
  the run's sampler); the reference is their mean and its own noise variance is
  mean((A - B)^2) / 4, which is subtracted from the MSE of the test images ("RMSE" is the
  corrected value, "raw" the uncorrected one). Each image is also compared with the other
  renderer's reference, and the two references with each other, to show both render one image.
- RMSE: over all pixels and the three channels of linear RGB radiance.
- Equal error: Mitsuba's (time, RMSE) points are interpolated piecewise linearly in log-log
  (outside them extrapolated with RMSE ~ t^-1/2) to find the time Mitsuba needs to reach
  lancer's RMSE at N spp; "ratio" = that time / lancer's time (> 1: lancer is faster; the target
  is >= 3).
"""

import argparse
import glob
import json
import os
import resource
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(HERE, "out")
W = H = 256


def loadavg():
    return os.getloadavg()[0]


def pick_variant(mi):
    for p in ("/usr/lib/x86_64-linux-gnu/libLLVM-19.so", "/usr/lib/x86_64-linux-gnu/libLLVM-18.so",
              "/usr/lib/x86_64-linux-gnu/libLLVM-17.so", "/usr/lib/x86_64-linux-gnu/libLLVM-16.so"):
        if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(p):
            os.environ["DRJIT_LIBLLVM_PATH"] = p
    try:
        mi.set_variant("llvm_ad_rgb")
        import drjit as dr
        x = dr.llvm.Float([1.0, 2.0])  # fails here when libLLVM is missing
        dr.eval(x * 2)
        return "llvm_ad_rgb"
    except Exception as e:  # noqa: BLE001
        print(f"llvm_ad_rgb unavailable ({e}); using scalar_rgb", file=sys.stderr)
        mi.set_variant("scalar_rgb")
        return "scalar_rgb"


def read_exr(mi, path):
    return np.array(mi.Bitmap(path), dtype=np.float64)[..., :3]


def mse(a, b):
    return float(np.mean((a - b) ** 2))


def cpu(who):
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def lancer(args, spp, seed, name):
    exr = os.path.join(OUT, f"{name}.exr")
    js = os.path.join(OUT, f"{name}.json")
    cmd = [args.lancer, "render", args.lancer_scene, "-o", exr, "--spp", str(spp), "--seed",
           str(seed), "--quiet", "--stats-json", js]
    c0, t0 = cpu(resource.RUSAGE_CHILDREN), time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True)
    wall, c = time.perf_counter() - t0, cpu(resource.RUSAGE_CHILDREN) - c0
    with open(js) as f:
        stats = json.load(f)
    return stats["seconds"], wall, c, exr


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lancer", default=os.path.join(ROOT, "target", "release", "lancer"),
                    help="the lancer binary (default: this repository's release build)")
    ap.add_argument("--spp", default="16,64,256,1024")
    ap.add_argument("--repeat", type=int, default=1,
                    help="time each test render this many times (interleaved), keep the fastest")
    ap.add_argument("--lancer-scene", default="scenes/cornell-box.toml",
                    help="lancer's scene, relative to the repository root")
    ap.add_argument("--tag", default="", help="suffix of this run's test images and results")
    ap.add_argument("--ref-spp", type=int, default=2048, help="spp of each reference (two halves)")
    ap.add_argument("--reuse-refs", action="store_true", help="keep references already in out/")
    ap.add_argument("--sampler", default="independent", help="Mitsuba sampler plugin")
    ap.add_argument("--max-depth", type=int, default=9,
                    help="Mitsuba max_depth (9 = lancer's 8: Mitsuba counts path segments)")
    ap.add_argument("--clear-jit-cache", action="store_true",
                    help="empty Dr.Jit's kernel cache (~/.drjit) first, so the first call compiles")
    args = ap.parse_args()
    spps = [int(s) for s in args.spp.split(",")]
    os.makedirs(OUT, exist_ok=True)

    if args.clear_jit_cache:
        for f in glob.glob(os.path.expanduser("~/.drjit/*.llvm.*.bin")):
            os.remove(f)
    t_import = time.perf_counter()
    import mitsuba as mi
    import drjit as dr
    variant = pick_variant(mi)
    scene = mi.load_file(os.path.join(HERE, "cornell-box.xml"), max_depth=args.max_depth,
                         sampler=args.sampler)
    t_import = time.perf_counter() - t_import

    def mitsuba(spp, seed):
        c0, t0 = cpu(resource.RUSAGE_SELF), time.perf_counter()
        img = np.array(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)[..., :3]
        return time.perf_counter() - t0, img, cpu(resource.RUSAGE_SELF) - c0

    lv = subprocess.run([args.lancer, "--version"], capture_output=True, text=True).stdout.strip()
    print(f"lancer: {args.lancer} ({lv}); Mitsuba {mi.__version__} {variant}, drjit {dr.__version__}, "
          f"libLLVM {os.environ.get('DRJIT_LIBLLVM_PATH', '-')}, sampler {args.sampler}, "
          f"max_depth {args.max_depth}; lancer scene {args.lancer_scene}; {os.cpu_count()} cores; "
          f"import+load {t_import:.2f} s",
          flush=True)

    # Mitsuba's very first call: compiles the path tracer (from an empty cache with --clear-jit-cache).
    t_first, _, _ = mitsuba(spps[0], 99)
    print(f"mitsuba first call ({spps[0]} spp, JIT compile included): {t_first:.3f} s", flush=True)

    rows = {n: dict(spp=n, tl=[], wl=[], cl=[], tm=[], cm=[], tm_cold=None, load=[]) for n in spps}
    for rep in range(args.repeat):
        for n in spps:
            r = rows[n]
            la = loadavg()
            tl, wl, cl, r["exr"] = lancer(args, n, 0, f"lancer{args.tag}_{n}")
            if r["tm_cold"] is None:
                r["tm_cold"], _, _ = mitsuba(n, 1000 + n)
            tm, img, cm = mitsuba(n, n)
            mi.Bitmap(img.astype(np.float32)).write(os.path.join(OUT, f"mitsuba{args.tag}_{n}.exr"))
            for k, v in (("tl", tl), ("wl", wl), ("cl", cl), ("tm", tm), ("cm", cm), ("load", la)):
                r[k].append(v)
            print(f"  {n:5d} spp: lancer {tl:8.3f} s (wall {wl:.3f}, cpu {cl:.2f}), mitsuba {tm:8.3f} s "
                  f"(cpu {cm:.2f}; first call at this spp {r['tm_cold']:.3f}); load avg {la:.2f}", flush=True)
    rows = list(rows.values())
    for r in rows:
        r["tl_all"], r["tm_all"] = r["tl"], r["tm"]
        for k in ("tl", "wl", "cl", "tm", "cm"):
            r[k] = min(r[k])

    # References: two halves each, other seeds.
    half = args.ref_spp // 2
    refs = {}
    for who in ("lancer", "mitsuba"):
        halves = []
        for k, seed in enumerate((7001, 7002)):
            # Mitsuba's references are rendered with the run's sampler (their noise differs).
            tag = "" if who == "lancer" else f"_{args.sampler}"
            path = os.path.join(OUT, f"{who}_ref{tag}_{args.ref_spp}_{k}.exr")
            if not (args.reuse_refs and os.path.exists(path)):
                t0 = time.perf_counter()
                if who == "lancer":
                    lancer(args, half, seed, f"lancer_ref_{args.ref_spp}_{k}")
                else:
                    _, img, _ = mitsuba(half, seed)
                    mi.Bitmap(img.astype(np.float32)).write(path)
                print(f"  reference {who} half {k}: {half} spp, {time.perf_counter() - t0:.1f} s", flush=True)
            halves.append(read_exr(mi, path))
        ref = 0.5 * (halves[0] + halves[1])
        refs[who] = (ref, mse(halves[0], halves[1]) / 4.0)
        mi.Bitmap(ref.astype(np.float32)).write(os.path.join(OUT, f"{who}_ref{tag}.exr"))
        mi.util.write_bitmap(os.path.join(OUT, f"{who}_ref{tag}.png"), ref.astype(np.float32), write_async=False)

    (lref, lvar), (mref, mvar) = refs["lancer"], refs["mitsuba"]
    for r in rows:
        li = read_exr(mi, r["exr"])
        mimg = read_exr(mi, os.path.join(OUT, f"mitsuba{args.tag}_{r['spp']}.exr"))
        el, em = mse(li, lref), mse(mimg, mref)
        r.update(el_raw=el ** 0.5, em_raw=em ** 0.5, el=max(el - lvar, 1e-30) ** 0.5,
                 em=max(em - mvar, 1e-30) ** 0.5,
                 # against the other renderer's reference (a check: the references agree)
                 el_x=max(mse(li, mref) - mvar, 1e-30) ** 0.5, em_x=max(mse(mimg, lref) - lvar, 1e-30) ** 0.5)

    def mitsuba_time_for(err, key_t):
        pts = sorted((r[key_t], r["em"]) for r in rows)
        lt = np.log([p[0] for p in pts])
        le = np.log([p[1] for p in pts])
        e = np.log(err)
        if e <= le[-1]:
            return float(np.exp(lt[-1] + 2.0 * (le[-1] - e)))
        if e >= le[0]:
            return float(np.exp(lt[0] - 2.0 * (e - le[0])))
        for i in range(len(pts) - 1):
            if le[i] >= e >= le[i + 1]:
                f = (e - le[i]) / (le[i + 1] - le[i])
                return float(np.exp(lt[i] + f * (lt[i + 1] - lt[i])))
        raise AssertionError

    print()
    print("| spp | lancer s | lancer Msamples/s | lancer RMSE (raw) | Mitsuba s (first call) "
          "| Mitsuba Msamples/s | Mitsuba RMSE (raw) | Mitsuba s at lancer's RMSE | ratio |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    ratios = []
    for r in rows:
        px = W * H * r["spp"]
        teq = mitsuba_time_for(r["el"], "tm")
        ratio = teq / r["tl"]
        ratios.append(ratio)
        print(f"| {r['spp']} | {r['tl']:.2f} | {px / r['tl'] / 1e6:.2f} | {r['el']:.5f} ({r['el_raw']:.5f}) "
              f"| {r['tm']:.2f} ({r['tm_cold']:.2f}) | {px / r['tm'] / 1e6:.2f} "
              f"| {r['em']:.5f} ({r['em_raw']:.5f}) | {teq:.2f} | {ratio:.2f} |")
    print()
    print(f"equal-error ratio t_mitsuba / t_lancer: {', '.join(f'{x:.2f}' for x in ratios)} "
          f"(geometric mean {float(np.exp(np.mean(np.log(ratios)))):.2f}; target >= 3)")
    cold = [mitsuba_time_for(r["el"], "tm_cold") / r["tl"] for r in rows]
    walls = [mitsuba_time_for(r["el"], "tm") / r["wl"] for r in rows]
    cpus = [mitsuba_time_for(r["el"], "cm") / r["cl"] for r in rows]
    print(f"with Mitsuba's first-call times instead: {', '.join(f'{x:.2f}' for x in cold)}; "
          f"with lancer's process wall time: {', '.join(f'{x:.2f}' for x in walls)}; "
          f"in CPU seconds (both): {', '.join(f'{x:.2f}' for x in cpus)}")
    print("CPU seconds lancer / Mitsuba: " + ", ".join(f"{r['spp']}: {r['cl']:.2f} / {r['cm']:.2f}" for r in rows))

    print("RMSE against the other renderer's reference (its noise subtracted), lancer / Mitsuba: "
          + ", ".join(f"{r['spp']}: {r['el_x']:.5f} / {r['em_x']:.5f}" for r in rows))
    cross = mse(lref, mref)
    bias2 = cross - lvar - mvar
    print(f"references ({args.ref_spp} spp each): own noise RMSE lancer {lvar ** 0.5:.5f}, "
          f"mitsuba {mvar ** 0.5:.5f}; lancer vs mitsuba RMSE {cross ** 0.5:.5f} (noise alone: "
          f"{(lvar + mvar) ** 0.5:.5f}; excess {np.sign(bias2) * abs(bias2) ** 0.5:.5f})")
    ml, mm = lref.mean(axis=(0, 1)), mref.mean(axis=(0, 1))
    print(f"mean radiance lancer {np.round(ml, 5)}, mitsuba {np.round(mm, 5)}, "
          f"mitsuba / lancer {np.round(mm / ml, 5)}")
    both = np.concatenate([lref, mref, np.abs(lref - mref) * 4.0], axis=1).astype(np.float32)
    mi.util.write_bitmap(os.path.join(OUT, f"refs_lancer_mitsuba_{args.sampler}_absdiff4x.png"), both, write_async=False)
    with open(os.path.join(OUT, f"results{args.tag}.json"), "w") as f:
        json.dump(dict(variant=variant, mitsuba=mi.__version__, sampler=args.sampler,
                       max_depth=args.max_depth, lancer_scene=args.lancer_scene, first_call=t_first, rows=[
                           {k: v for k, v in r.items() if k != "exr"} for r in rows],
                       ratios=ratios, ratios_cpu=cpus, ref_spp=args.ref_spp, ref_noise_rmse=[lvar ** 0.5, mvar ** 0.5],
                       cross_rmse=cross ** 0.5, mean_lancer=ml.tolist(), mean_mitsuba=mm.tolist()),
                  f, indent=1)


if __name__ == "__main__":
    main()
