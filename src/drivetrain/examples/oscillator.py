"""Run the Oscillator example and print a short summary.

    python -m drivetrain.examples.oscillator

Two 1 kg masses on 1e4 N/m springs are driven at their resonance (15.9 Hz) by 1 N sine forces;
the second one also has a 10 N/(m/s) damper.  The undamped mass's oscillation grows linearly,
the damped one settles to a steady amplitude.
"""

import sys
import time


def main():
    import drivetrain as dt
    from drivetrain.examples import path

    try:
        started = time.perf_counter()
        model = dt.load(path("Oscillator"))
        result = model.simulate()
    except dt.ModelError as error:
        for line in str(error).splitlines():
            print(line, file=sys.stderr)
        return 1
    elapsed = time.perf_counter() - started
    print(f"Oscillator: simulated {result.time[0]:g} to {result.time[-1]:g} s "
          f"({len(result)} samples, {elapsed:.2f} s wall time)")
    for mass in ("mass1", "mass2"):
        x = result[f"{mass}.x"]
        late = x[result.time >= result.time[-1] - 0.1]
        print(f"  {mass}: peak |x| {abs(x).max() * 1000:.2f} mm, amplitude over the last 0.1 s "
              f"{abs(late).max() * 1000:.2f} mm, final v {result[f'{mass}.v'][-1]:+.4f} m/s")
    print("  mass1 is undamped and driven at resonance, so its amplitude keeps growing; "
          "mass2's damper holds it at a steady amplitude.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
