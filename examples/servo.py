#!/usr/bin/env python3
"""Servo the camera back from a paper scenario with several control laws.

    PYTHONPATH=build/python /usr/bin/python3 examples/servo.py paper-rot180
    PYTHONPATH=build/python /usr/bin/python3 examples/servo.py my-scenario.json --methods ibvs-mean,jplus-points

Learned matrices are cached as invjac-servo caches them (~/.cache/invjac).
"""
import argparse

import numpy as np

import invjac


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario", nargs="?", default="paper-rot180",
                    help="|".join(invjac.paper_scenarios()) + " or a scenario .json")
    ap.add_argument("--methods", default="jplus-points,ibvs-current,ibvs-mean",
                    help="comma-separated, from: " + ", ".join(invjac.servo_methods()))
    args = ap.parse_args()

    sc = invjac.load_scenario(args.scenario)
    angle = np.degrees(np.linalg.norm(invjac.thetau(sc.initial_displacement)))
    print(f"{sc.name}: initial rotation {angle:.1f} deg, "
          f"translation {np.linalg.norm(sc.initial_displacement[:3, 3]):.3f} m, gain {sc.lambda_}")
    for m in args.methods.split(","):
        r = invjac.run_servo(sc, m)
        s = r.summary
        print(f"{m:16s} {r.stop_reason:15s} {r.iterations:5d} iterations  "
              f"final {s['final_translation_error_m']:.2e} m {s['final_rotation_error_deg']:.2e} deg  "
              f"corner path {np.linalg.norm(np.diff(r.corners, axis=0), axis=2).sum(axis=0).mean():.0f} px")


if __name__ == "__main__":
    main()
