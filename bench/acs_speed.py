"""Speed of the batch ACS (TRIAD + gating + AS rule) over a full day.

    python bench/acs_speed.py [--repeats 7]

Synthetic streams (a 1-RPO attitude, turning field, PS sets every 6 s): a day of
TAM samples at 5 s (17,280) and at 1 s (86,400), through
core.acs.processor.acs_from_streams (pairing, PS interpolation, TRIAD, gating, AS rule);
and a spin day (1 rpm about +Y, seed 000 section 6) at 1 s with spin_mode auto
(detected: an AS set every 6 s) and nonspin (the 1 deg rule: an AS set at
nearly every sample, the worst case of the sequential AS search).  Also the
streaming path message by message (as the node feeds it) for 1 hour at 5 s,
with the cost per TAM message.  Quotes the median of the repeats.  Writes
bench/results/acs_speed.json/.md.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.acs.acs_triad import ACS_TRIAD
from sampex_att_ros.core.acs.config import AcsConfig
from sampex_att_ros.core.acs.stream import AcsStream, acs_from_streams
from sampex_att_ros.core.streams.feed import Feed
from sampex_att_ros.core.streams.records import FssSamples, PsSets, TamSamples

OUT = Path(__file__).resolve().parent / "results"
T0 = 836_179_200.0


def streams(n: int, dt: float, rate_rad_s: float = 2 * np.pi / 5800) -> tuple[FssSamples, TamSamples, PsSets]:
    t = T0 + dt * np.arange(n)
    rot = Rotation.from_rotvec([0.0, 0.0, -np.pi / 2]) * Rotation.from_rotvec(
        np.outer(rate_rad_s * (t - T0), [0.0, 1.0, 0.0]))

    def field(tt: np.ndarray) -> np.ndarray:
        ph = 2 * np.pi * (tt - T0) / 2900.0
        return 3e-5 * np.stack([0.3 * np.cos(ph), np.sin(ph), np.cos(ph)], axis=1)

    ps_t = T0 - 3.0 + 6.0 * np.arange(int(n * dt / 6) + 3)
    m = ps_t.size
    ps = PsSets(t_s=ps_t, sequence=np.arange(m), r_gei_m=np.ones((m, 3)), v_gei_mps=np.ones((m, 3)),
                lat_rad=np.zeros(m), lon_rad=np.zeros(m), alt_m=np.zeros(m), b_model_gei_T=field(ps_t),
                sun_gei=np.tile([1.0, 0.0, 0.0], (m, 1)), in_eclipse=np.zeros(m, bool))
    fss = FssSamples(t_s=t, sun_present=np.ones(n, bool), alpha_rad=np.zeros(n), beta_rad=np.zeros(n),
                     sun_body=rot.apply(np.tile([1.0, 0.0, 0.0], (n, 1)), inverse=True))
    return fss, TamSamples(t_s=t.copy(), b_body_T=rot.apply(field(t), inverse=True)), ps


def timed(fn, repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    rows = []
    cases = [("batch, one day at 5 s", 17_280, 5.0, 2 * np.pi / 5800, "auto"),
             ("batch, one day at 1 s", 86_400, 1.0, 2 * np.pi / 5800, "auto"),
             ("batch, spin day (1 rpm) at 1 s, spin_mode auto", 86_400, 1.0, 0.1053, "auto"),
             ("batch, spin day (1 rpm) at 1 s, spin_mode nonspin", 86_400, 1.0, 0.1053, "nonspin")]
    for name, n, dt, rate, mode in cases:
        fss, tam, ps = streams(n, dt, rate)
        cfg = AcsConfig(spin_mode=mode)
        out = acs_from_streams(fss, tam, ps, cfg)
        runs = timed(lambda: acs_from_streams(fss, tam, ps, cfg), args.repeats)  # noqa: B023
        rows.append({"case": name, "samples": n, "median_s": float(np.median(runs)),
                     "min_s": float(np.min(runs)), "runs_s": runs, "as_sets": int(out.emit.sum()),
                     "spin_fraction": float(out.spin.mean())})
    fss, tam, ps = streams(720, 5.0)

    def streaming() -> None:
        st = AcsStream()
        j = 0
        for i in range(720):
            if j < len(ps) and ps.t_s[j] <= tam.t_s[i]:
                st.add_ps(t_s=ps.t_s[j:j + 1], sun_gei=ps.sun_gei[j:j + 1],
                          b_model_gei_T=ps.b_model_gei_T[j:j + 1], in_eclipse=ps.in_eclipse[j:j + 1])
                j += 1
            st.add_fss(t_s=fss.t_s[i:i + 1], sun_present=fss.sun_present[i:i + 1],
                       sun_body=fss.sun_body[i:i + 1])
            st.add_tam(t_s=tam.t_s[i:i + 1], b_body_T=tam.b_body_T[i:i + 1])
        st.flush()

    runs = timed(streaming, max(3, args.repeats // 2))
    rows.append({"case": "streaming, 1 h at 5 s, message by message (PS, FSS, TAM)", "samples": 720,
                 "median_s": float(np.median(runs)), "min_s": float(np.min(runs)), "runs_s": runs,
                 "per_tam_sample_us": 1e6 * float(np.median(runs)) / 720})

    def batched(size: int = 64) -> None:
        """As the acs_triad node feeds it: what arrived, ``size`` messages at a time, per stream."""
        feed = Feed(ACS_TRIAD)
        t_all = np.concatenate([ps.t_s, fss.t_s, tam.t_s])
        which = np.concatenate([np.zeros(len(ps), int), np.ones(len(fss), int), np.full(len(tam), 2)])
        order = np.lexsort((which, t_all))
        records = (ps, fss, tam)
        for k in range(0, order.shape[0], size):
            chunk = order[k:k + size]
            for j, name in enumerate(ACS_TRIAD.inputs):
                rows_j = np.sort(chunk[which[chunk] == j] - [0, len(ps), len(ps) + len(fss)][j])
                if rows_j.size:
                    feed.add(name, records[j].select(np.isin(np.arange(len(records[j])), rows_j)))
        feed.flush()

    runs = timed(batched, max(3, args.repeats // 2))
    rows.append({"case": "streaming, 1 h at 5 s, in batches of 64 messages (as the node feeds)",
                 "samples": 720, "median_s": float(np.median(runs)), "min_s": float(np.min(runs)),
                 "runs_s": runs, "per_tam_sample_us": 1e6 * float(np.median(runs)) / 720})
    OUT.mkdir(parents=True, exist_ok=True)
    meta = {"python": platform.python_version(), "numpy": np.__version__, "machine": platform.machine(),
            "repeats": args.repeats}
    (OUT / "acs_speed.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")
    md = ["| case | TAM samples | AS sets | median (s) | min (s) | per TAM message (us) |",
          "|---|---|---|---|---|---|"]
    md += [f"| {r['case']} | {r['samples']} | {r.get('as_sets', '')} | {r['median_s']:.3f} | "
           f"{r['min_s']:.3f} | {r['per_tam_sample_us']:.0f} |" if "per_tam_sample_us" in r else
           f"| {r['case']} | {r['samples']} | {r.get('as_sets', '')} | {r['median_s']:.3f} | "
           f"{r['min_s']:.3f} | |" for r in rows]
    (OUT / "acs_speed.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
