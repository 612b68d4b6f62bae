"""Overhead of stepping a batch from Python (issue 17: at most 5 % over
Rust). The same 64-variant batch of prototype robots as `braidworm bench`
(`bench_model` in src/gpu/bench.rs: wave speed, static and kinetic friction
varied) is stepped on the CPU from Python (`Batch.step`) and from Rust
(`examples/step_batch.rs`, a `Simulation` as the package's), in alternating
rounds so that both see the same load; each side reports the median wall
time per frame.

    python python/bench/step_overhead.py [--variants 64] [--frames 2] [--rounds 3]

Needs `cargo build --release --example step_batch` and the package
installed (`maturin develop --release -m python/Cargo.toml`).
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import time

import braidworm

ROOT = pathlib.Path(__file__).resolve().parents[2]


def bench_scenarios(variants):
    base = braidworm.Scenario.load("prototype")
    out = []
    for i in range(variants):
        f = i / (variants - 1) if variants > 1 else 0.5
        out.append(base.with_overrides({
            "actuation.wave_speed": 0.10 + 0.10 * f,
            "ground.mu_static": 0.7 + 0.2 * f,
            "ground.mu_kinetic": 0.6 + 0.1 * f,
        }))
    return out


def python_walls(variants, frames, repeats):
    batch = braidworm.Batch(bench_scenarios(variants), backend="cpu")
    batch.step(1)
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        batch.step(frames)
        walls.append(time.perf_counter() - start)
    return walls


def rust_walls(variants, frames, repeats):
    exe = ROOT / "target" / "release" / "examples" / "step_batch"
    out = subprocess.run([str(exe), str(variants), str(frames), str(repeats)],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["walls_s"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variants", type=int, default=64)
    p.add_argument("--frames", type=int, default=2)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--repeats", type=int, default=2)
    a = p.parse_args()
    rust, py = [], []
    for r in range(a.rounds):
        rust += rust_walls(a.variants, a.frames, a.repeats)
        py += python_walls(a.variants, a.frames, a.repeats)
        print(f"round {r + 1}: rust {rust[-a.repeats:]} s, python {py[-a.repeats:]} s", flush=True)
    r, q = statistics.median(rust) / a.frames, statistics.median(py) / a.frames
    print(json.dumps({
        "variants": a.variants,
        "frames": a.frames,
        "runs_each": len(rust),
        "rust_s_per_frame": r,
        "python_s_per_frame": q,
        "overhead_percent": 100 * (q / r - 1),
    }))


if __name__ == "__main__":
    main()
