"""The notebooks: committed without outputs, executed (once, by the docs build: the
``built_docs`` fixture of ``conftest.py``), and saying what they print.

Each notebook's text states numbers ("cuts the settled tracking error 48x"). ``KEY_OUTPUTS``
pairs each such statement with the printed output it is read from: the statement must be in
the notebook's text, and today's output must round to the number it states (to one unit of its
last digit, or the stated tolerance). A change that moves a result therefore fails here until the
text is brought up to date.
"""

import re
from pathlib import Path

import nbformat
import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))

#: notebook -> [(statement in its text, regex over its printed output, stated value[, tol])]
KEY_OUTPUTS: dict[str, list[tuple]] = {
    "01_torsional_bottom": [
        ("cuts the settled tracking error 35x", r"Fig\. 4: linear / adaptive = ([\d.]+)", "35"),
        ("falls to 0.0139 deg from 1.21 deg",
         r"(?m)^adaptive\s+\|\s+[\d.]+ deg\s+([\d.]+) deg", "0.0139"),
        ("falls to 0.0139 deg from 1.21 deg",
         r"(?m)^linear\s+\|\s+[\d.]+ deg\s+([\d.]+) deg", "1.21"),
        ("falls to 2.39 deg RMS from 16.97 deg",
         r"(?m)^adaptive\s+\|[^|\n]*\|\s+([\d.]+) deg", "2.39"),
        ("falls to 2.39 deg RMS from 16.97 deg",
         r"(?m)^linear\s+\|[^|\n]*\|\s+([\d.]+) deg", "16.97"),
        ("a ratio of 0.141 against the paper's 0.25", r"Fig\. 5: adaptive / linear = ([\d.]+)",
         "0.141"),
        ("gives 0.473 of the linear loop's disturbance response",
         r"u_dc alone \(NN frozen\) / linear: .* disturbance ([\d.]+)", "0.473"),
        ("reaches only 0.529", r"Fig\. 5: adaptive / linear = \S+ \(paper: <= 0.25\); without "
         r"u_dc ([\d.]+)", "0.529"),
        ("0.0184 deg against 0.0253 deg",
         r"(?m)^adaptive-no-u_dc\s+\|\s+([\d.]+) deg", "0.0184"),
        ("0.0184 deg against 0.0253 deg", r"(?m)^adaptive\s+\|\s+([\d.]+) deg", "0.0253"),
        ("on the linear physics the edge is 0.097",
         r"without u_dc on the linear physics \(28\): largest stable q_scale ([\d.]+)", "0.097"),
        ("the first flexible mode at 16.9 rad/s",
         r"without u_dc on the linear physics \(28\).*crosses: [+-][\d.]+ \+- ([\d.]+)j",
         "16.9"),
        ("from 0.20 1/s with the NN gain at zero",
         r"without u_dc NN gain -> 0\s.*-([\d.]+) @ 16", "0.20"),
        ("to 0.10 at that design's scale", r"without u_dc design\s.*-([\d.]+) @ 16", "0.10"),
        ("With `u_dc` the edge on the linear physics is 0.673",
         r"with u_dc\s+on the linear physics \(28\): largest stable q_scale ([\d.]+)", "0.673"),
        ("a decay rate of 0.58 1/s even at the edge", r"with u_dc\s+edge\s.*-([\d.]+) @ 18",
         "0.58"),
        ("the second flexible mode at 28.6 rad/s",
         r"with u_dc\s+on the linear physics \(28\).*crosses: [+-][\d.]+ \+- ([\d.]+)j",
         "28.6"),
        ("The rigid model (30) allows 2.47",
         r"with u_dc\s+on the model \(30\): largest stable q_scale ([\d.]+)", "2.47"),
        ("within 0.007 at every fraction of the edge tried",
         r"largest \|simulated - predicted\| Fig\. 5 ratio below the edge: ([\d.]+)", "0.007"),
        ("fall to 0.12 and 0.27 of the linear response",
         r"(?m)^\s*0\.50\s+[\d.]+\s+\|.*\|\s+([\d.]+)(?:\s+[\d.]+){4}$", "0.12"),
        ("fall to 0.12 and 0.27 of the linear response",
         r"(?m)^\s*0\.50\s+[\d.]+\s+\|.*\|\s+[\d.]+\s+([\d.]+)(?:\s+[\d.]+){3}$", "0.27"),
        ("predicted at 0.25 or below from 0.20 of the edge on",
         r"predicted ratio <= 0.25 from ([\d.]+) x the edge", "0.20"),
        ("measured at 0.224 at 0.25 of the edge",
         r"(?m)^\s*0\.25\s+[\d.]+\s+\|[^|\n]*\|\s+([\d.]+)", "0.224"),
        ("from 25.2 at 0.25 of the edge to 35.1 at the design and 151 at 0.75",
         r"(?m)^\s*0\.25\s+[\d.]+\s+\|\s+([\d.]+)", "25.2"),
        ("from 25.2 at 0.25 of the edge to 35.1 at the design and 151 at 0.75",
         r"(?m)^\s*0\.50\s+[\d.]+\s+\|\s+([\d.]+)", "35.1"),
        ("from 25.2 at 0.25 of the edge to 35.1 at the design and 151 at 0.75",
         r"(?m)^\s*0\.75\s+[\d.]+\s+\|\s+([\d.]+)", "151"),
        ("the truth runs stay within their bounds over 160 s",
         r"1\.5 x the edge, disturbance: stays within its bounds to t = (\d+) s", "160"),
        ("tracking diverges at 11.0 s", r"2\.0 x the edge, tracking\s*: diverges at ([\d.]+) s",
         "11.0"),
        ("the disturbance run at 14.3 s",
         r"2\.0 x the edge, disturbance: diverges at ([\d.]+) s", "14.3"),
        ("= 20.2 > b = 13.5", r"\|dh/du\|/2 = ([\d.]+) > b", "20.2"),
        ("0.0261 deg against the adaptive run's 0.0253 deg",
         r"nn-linearised\s+\|\s+([\d.]+) deg", "0.0261"),
        ("0.0261 deg against the adaptive run's 0.0253 deg",
         r"(?m)^adaptive\s+\|\s+([\d.]+) deg", "0.0253"),
        ("2.41 deg against 2.39 deg", r"nn-linearised\s+\|[^|\n]*\|\s+([\d.]+) deg", "2.41"),
        ("does not help at 1.12 deg", r"linear-integral\s+\|\s+([\d.]+) deg", "1.12"),
    ],
    "02_torsional_middle": [
        ("is 127.5 (the entry of $A_m$ (39) it repeats)", r"A_c\[1, 2\] = ([\d.]+)", "127.5"),
        ("by about $-4200$ per unit rate", r"held continuous \(old\)(?:\s+\S+){3}\s+(\S+)",
         "-4200", 100),
        ("formula gives about $-4300$", r"-K4 T\^2/12 on theta2''': (\S+)", "-4300", 100),
        ("about 48 times as large with today's weight",
         r"today's design : bias term / rate term = -([\d.]+)", "48"),
        ("diverges at about 0.24 s in tracking", r"(?m)^old recipe\s.*?diverges at ([\d.]+) s",
         "0.24"),
        ("and 0.13 s under the disturbance",
         r"(?m)^old recipe\s.*?diverges at [\d.]+ s\s+diverges at ([\d.]+) s", "0.13"),
        ("grows at about 69 1/s", r"(?m)^old recipe\s+\+([\d.]+)", "69"),
        ("the loop diverges in about 0.7 s",
         r"(?m)^today's design, held observer\s.*?diverges at ([\d.]+) s", "0.7"),
        ("Today's `q_scale`, about 0.035", r"(?m)^today's design\s+own\s+([\d.]+)", "0.035"),
        ("half the edge on the linear physics (about 0.07)",
         r"(?m)^today's design\s+own\s+\S+\s+\S+ at\s+\S+ rad/s\s+([\d.]+) at", "0.07"),
        ("the edge on the model is about 0.35", r"(?m)^today's design\s+own\s+\S+\s+([\d.]+) at",
         "0.35"),
        ("at about 32 rad/s",
         r"(?m)^today's design\s+own\s+\S+\s+\S+ at\s+\S+ rad/s\s+\S+ at\s+([\d.]+) rad/s", "32"),
        ("on the model the crossing is at about 25 rad/s",
         r"(?m)^today's design\s+own\s+\S+\s+\S+ at\s+([\d.]+) rad/s", "25"),
        ("(about 0.008 on the physics)",
         r"(?m)^no u_dc\s+own\s+\S+\s+\S+ at\s+\S+ rad/s\s+([\d.]+) at", "0.008"),
        ("tracking about 0.23 deg against 0.12", r"(?m)^no u_dc\s+q_scale.*tracking RMS ([\d.]+)",
         "0.23"),
        ("disturbance RMS about 6.2 deg against 5.8",
         r"(?m)^no u_dc\s+q_scale.*disturbance RMS ([\d.]+)", "6.2"),
        ("about 4.0 deg in tracking", r"(?m)^Q = I in normal coordinates\s+q_scale.*tracking RMS "
         r"([\d.]+)", "4.0"),
        ("about 31 deg under the disturbance",
         r"(?m)^Q = I in normal coordinates\s+q_scale.*disturbance RMS ([\d.]+)", "31"),
        ("linear about 5.4 deg", r"(?m)^linear\s+([\d.]+) deg", "5.4"),
        ("about 0.77 deg, adaptive", r"(?m)^nn-frozen\s+([\d.]+) deg", "0.77"),
        ("adaptive about 0.12 deg", r"(?m)^adaptive\s+([\d.]+) deg", "0.12"),
        ("ratio adaptive/linear is about 0.015", r"steady-state error adaptive / linear: ([\d.]+)",
         "0.015"),
        ("about 37, 11 and 5.8 deg", r"(?m)^linear\s.*\s([\d.]+) deg$", "37"),
        ("about 37, 11 and 5.8 deg", r"(?m)^nn-frozen\s.*\s([\d.]+) deg$", "11"),
        ("linear/adaptive is about 6.3", r"linear / adaptive \(Fig\. 8\): ([\d.]+)", "6.3"),
        ("(adaptive / NN linearised 0.99 and 1.00)",
         r"adaptive / NN linearised: tracking ([\d.]+)", "0.99"),
        ("(adaptive / NN linearised 0.99 and 1.00)",
         r"adaptive / NN linearised: tracking \S+ disturbance ([\d.]+)", "1.00"),
        ("about 0.12 deg in tracking and 5.8 deg under", r"(?m)^nn-linearised\s+([\d.]+) deg",
         "0.12"),
        ("about 0.12 deg in tracking and 5.8 deg under",
         r"(?m)^nn-linearised\s.*\s([\d.]+) deg$", "5.8"),
        ("about 4.4 deg in tracking and 40 deg under", r"(?m)^linear-integral\s+([\d.]+) deg",
         "4.4"),
        ("about 4.4 deg in tracking and 40 deg under",
         r"(?m)^linear-integral\s.*\s([\d.]+) deg$", "40"),
        ("the predicted growth (about 0.1 1/s)", r"(?m)^\s+1\.5\s+\S+\s+\+([\d.]+) 1/s", "0.1"),
        ("(RMS about 0.17 deg)", r"(?m)^\s+1\.5\s.*RMS ([\d.]+) deg", "0.17"),
        # past the edge the outcome is rounding's (the notebook's ensemble of 32 plants): the
        # text states the ranges over nine ensembles (three CPUs; six more offsets of k), and
        # each tolerance is that range (the stated value its middle), one unit of "about" wider:
        # lower end 0.19-0.29 deg, upper end 11.1-14.9 deg, 9-19 runs above 2 deg, the nominal
        # run 0.27-10.4 deg
        ("on every one of the 32 plants", r"(?m)^\s+1\.5 x edge: (\d+) of 32 diverge", "0"),
        ("the steady-state error spans from about 0.2 deg to between 11 and 15 deg",
         r"(?m)^\s+3 x edge: .*steady-state error ([\d.]+) to", "0.2", 0.1),
        ("the steady-state error spans from about 0.2 deg to between 11 and 15 deg",
         r"(?m)^\s+3 x edge: .*steady-state error [\d.]+ to ([\d.]+)", "13", 2.5),
        ("In about 9 to 19 of the 32", r"(?m)^\s+3 x edge: .*\((\d+) above 2 deg\)", "14", 6),
        ("gave 9 to 19 drifting runs and upper ends from 11.1 to 14.9 deg",
         r"(?m)^\s+3 x edge: .*\((\d+) above 2 deg\)", "14", 6),
        ("gave 9 to 19 drifting runs and upper ends from 11.1 to 14.9 deg",
         r"(?m)^\s+3 x edge: .*steady-state error [\d.]+ to ([\d.]+)", "13", 2.5),
        ("measured from 0.27 to 10.4 deg on different CPUs; it lies within the ensemble's range",
         r"(?m)^\s+3\s+[\d.]+\s+[+-].*steady-state error ([\d.]+) deg", "7.6", 7.5),
        ("all 32 runs diverge", r"(?m)^\s+10 x edge: (\d+) of 32 diverge", "32", 1),
        ("at 0.6 to 0.7 s", r"(?m)^\s+10 x edge: .*diverge, at ([\d.]+) to", "0.6", 0.2),
        ("at 0.6 to 0.7 s", r"(?m)^\s+10 x edge: .*diverge, at [\d.]+ to ([\d.]+) s", "0.7", 0.2),
        ("(about 8 deg)", r"(?m)^linear\s+\S+ deg\s+([\d.]+) deg", "8"),
        ("(about 2.5 1/s)", r"(?m)^\s+10\s+\S+\s+\+([\d.]+) 1/s", "2.5"),
    ],
    "03_cart_pendulum": [
        ("have eigenvalues $\\pm 4.909$ 1/s", r"zero-dynamics eigenvalues:\s*\[-([\d.]+)", "4.909"),
        ("have eigenvalues $\\pm 4.909$ 1/s", r"minimum phase: (\w+)", "False"),
        ("zeros at $\\pm 5.668$ rad/s", r"model    :.*'zero_reals': \[-([\d.]+)", "5.668"),
        ("which is $\\sqrt{g/l_p}$", r"sqrt\(g/l_p\) = ([\d.]+)", "5.668"),
        ("with margin 1.516", r"assumption 2 \(condition \(17\)\)\s+holds\s+([\d.]+)", "1.516"),
        ("within $[2.273, 2.686]$", r"dh/du = a1/.*? in \[([\d.]+), [\d.]+\]", "2.273"),
        ("`q_scale` is 2.158", r"Q = q_scale I in the normal coordinates, q_scale = ([\d.]+)",
         "2.158"),
        ("half the edge 4.317", r"largest stable scale ([\d.]+) of the sampled", "4.317"),
        ("the edge is higher (6.295)",
         r"on the linear physics .*largest stable q_scale ([\d.]+)", "6.295"),
        # the quantised cart loop amplifies rounding (README): a peak is stated to the spread
        # of the 16-plant ensemble the notebook prints, a divergence time to about a second
        ("within about 0.014 m of the origin", r"Fig\. 10: .*measured ([\d.]+), required",
         "0.014", 0.0025),
        ("the pendulum within about 0.61 deg", r"Fig\. 11: .*measured ([\d.]+), required",
         "0.61", 0.05),
        ("leaves its bounds at about 54.7 s",
         r"switching the NN off makes the loop unstable.*measured ([\d.]+)", "54.7", 1.0),
        # the 16-plant ensemble: the lower ends are stable, the upper ends move between CPUs
        # and ensembles; the text states their range over nine ensembles (three machines; six
        # more offsets of k), each tolerance that range (stated value its middle) plus one unit
        # of "about": |x| 0.0145-0.0170 m, |theta| 0.626-0.697 deg, leaving the bounds from
        # 53.9-54.6 s to 54.8-55.2 s, the square wave's |theta| 0.674-0.703 deg
        ("spans from 0.0138 m to an upper end between about 0.0145 and 0.017 m",
         r"(?m)^regulation\s+peak \|x\| ([\d.]+) to", "0.0138"),
        ("spans from 0.0138 m to an upper end between about 0.0145 and 0.017 m",
         r"(?m)^regulation\s+peak \|x\| [\d.]+ to ([\d.]+)", "0.01575", 0.0015),
        ("from 0.61 deg to between about 0.63 and 0.70 deg",
         r"(?m)^regulation\s.*peak \|theta\| ([\d.]+) to", "0.61"),
        ("from 0.61 deg to between about 0.63 and 0.70 deg",
         r"(?m)^regulation\s.*peak \|theta\| [\d.]+ to ([\d.]+)", "0.665", 0.045),
        ("the loop leaves its bounds between about 54 and 55 s", r"bounds at ([\d.]+) to [\d.]+ s",
         "54", 0.7),
        ("the loop leaves its bounds between about 54 and 55 s", r"bounds at [\d.]+ to ([\d.]+) s",
         "55", 0.5),
        ("spans from 0.61 deg to between about 0.67 and 0.70 deg",
         r"(?m)^square-wave\s.*peak \|theta\| ([\d.]+) to", "0.61"),
        ("spans from 0.61 deg to between about 0.67 and 0.70 deg",
         r"(?m)^square-wave\s.*peak \|theta\| [\d.]+ to ([\d.]+)", "0.685", 0.025),
        ("while the lower ends and the medians (0.0139 m) do not",
         r"(?m)^regulation\s+peak \|x\| .*\(median ([\d.]+)\)", "0.0139"),
        ("diverges at 17.6 s", r"low-bandwidth LQG alone .*measured ([\d.]+)", "17.6"),
        ("within 0.24 deg", r"high-bandwidth LQG alone .*measured ([\d.]+)", "0.24"),
        ("the pendulum stays within about 0.61 deg.", r"Figs\. 12-13: .*measured ([\d.]+)", "0.61",
         0.05),
        ("adaptive / NN linearised is 1.00 in regulation",
         r"(?m)^regulation$\n(?:.*\n)*?  adaptive / NN linearised: ([\d.]+)", "1.00"),
        ("0.99 on the square wave",
         r"(?m)^square-wave$\n(?:.*\n)*?  adaptive / NN linearised: ([\d.]+)", "0.99"),
        ("leaves its bounds about 10 s after the NN is switched off",
         r"(?m)^regulation$\n(?:.*\n)*?  nn-linearised .*leaves its bounds at ([\d.]+) s",
         "55", 1.5),
        ("(12.0 s against 17.6 s in regulation)",
         r"(?m)^regulation$\n(?:.*\n)*?  linear-integral .*leaves its bounds at ([\d.]+) s",
         "12.0"),
        ("(12.0 s against 17.6 s in regulation)",
         r"(?m)^regulation$\n(?:.*\n)*?  linear .*leaves its bounds at ([\d.]+) s", "17.6"),
    ],
    "04_your_own_plant": [
        ("relative degree 2", r"relative degree (\d)", "2"),
        ("$-1 \\pm 70.7i$", r"no friction\):\s*\[-1\.\s*-([\d.]+)j", "70.7"),
        ("the rigid-body model's $b = 33.34$", r"b = ([\d.]+)", "33.34"),
        ("(margin 8.337)", r"assumption 2 \(condition \(17\)\)\s+holds\s+([\d.]+)", "8.337"),
        ("Assumption 1 is inconclusive", r"assumption 1 \(unmodelled dynamics .*?\)\s+(\w+)",
         "inconclusive"),
        ("(margin 0.9998 1/s", r"assumption 1 \(unmodelled dynamics .*?\)\s+\w+\s+([\d.]+)",
         "0.9998"),
        ("on the plant linearised at the origin",
         r"sampled adaptive loop \(NN linearised\) on the two-mass line\S*\s+(\w+)", "holds"),
        ("from 0.0799 rad", r"linear\s+RMS\(y - y_l\) = ([\d.]+) rad", "0.0799"),
        ("to 0.0216 rad", r"adaptive RMS\(y - y_l\) = ([\d.]+) rad", "0.0216"),
        ("gives the same 0.0216 rad", r"nn-linearised RMS\(y - y_l\) = ([\d.]+) rad", "0.0216"),
        ("gives 0.0864 rad", r"linear-integral RMS\(y - y_l\) = ([\d.]+) rad", "0.0864"),
        # the FMU and the native run share one expression graph: equal bit for bit, so the
        # tolerance is none (0.0 stated is exactly 0.0 printed, not anything below 0.1)
        ("reproduces the native simulation exactly: the largest difference in $y$ is 0.0",
         r"max \|y_fmu - y_native\| = (\S+)", "0.0", 0.0),
    ],
    "05_fmu_cosimulation": [
        ("with no problem reported", r"validation problems: (\[\])", "[]"),
        # bit for bit: no tolerance on a stated 0.0
        ("0.0 in $x$", r"max \|x_fmu - x_native\|\s+= (\S+)", "0.0", 0.0),
        ("0.0 in $u$", r"max \|u_fmu - u_native\|\s+= (\S+)", "0.0", 0.0),
    ],
    "06_robustness": [
        ("the encoder quantum is 0.393 mrad", r"encoder quantum of the bottom disk: ([\d.]+)",
         "0.393"),
        ("settles to 15.49 mrad RMS", r"(?m)^\s+1\.00 \|\s+\S+\s+([\d.]+)", "15.49"),
        ("Every run of both campaigns stays within bounds",
         r"(?m)^adaptive\s+within bounds: (\d+)%", "100"),
        ("Every run of both campaigns stays within bounds",
         r"(?m)^linear only\s+within bounds: (\d+)%", "100"),
        ("0.175 to 0.545 mrad", r"settled RMS error: adaptive ([\d.]+) to", "0.175"),
        ("0.175 to 0.545 mrad", r"settled RMS error: adaptive \S+ to ([\d.]+) mrad", "0.545"),
        ("11.43 to 24.60 mrad", r"linear only ([\d.]+) to", "11.43"),
        ("11.43 to 24.60 mrad", r"linear only \S+ to ([\d.]+) mrad", "24.60"),
        ("(25.9x to 65x smaller)", r"on the same plant ([\d.]+)x to", "25.9"),
        ("(25.9x to 65x smaller)", r"on the same plant \S+x to ([\d.]+)x", "65"),
        ("Every adaptive run meets the specification",
         r"(?m)^adaptive\s+within bounds: 100%; .*: ([\d.]+)%", "100.0"),
        ("(0 of the 48 miss it)", r"no adaptive run misses the specification \((\d+) of 48\)",
         "0"),
        ("and no linear-only run does", r"(?m)^linear only\s+within bounds: 100%; .*: ([\d.]+)%",
         "0.0"),
        ("the largest settled error, 0.545 mrad", r"worst adaptive rms_error: ([\d.]+) mrad",
         "0.545"),
        ("(run 33: `J3` factor 1.18, `f_c3` factor 1.96)",
         r"worst adaptive rms_error: \S+ mrad \(run (\d+):", "33"),
        ("(run 33: `J3` factor 1.18, `f_c3` factor 1.96)",
         r"worst adaptive rms_error: .*?J3 factor ([\d.]+)", "1.18"),
        ("(run 33: `J3` factor 1.18, `f_c3` factor 1.96)",
         r"worst adaptive rms_error: .*?f_c3 factor ([\d.]+)", "1.96"),
        ("is 1.84x below the 1 mrad bound",
         r"worst adaptive rms_error: .*against the bound (\S+) mrad", "1"),
        ("is 1.84x below the 1 mrad bound", r"worst adaptive rms_error: .*: ([\d.]+)x below it",
         "1.84"),
        ("the largest steady-state error, 0.260 mrad",
         r"worst adaptive steady_state_error: ([\d.]+) mrad", "0.260"),
        ("is 1.92x below 0.5 mrad",
         r"worst adaptive steady_state_error: .*against the bound (\S+) mrad", "0.5"),
        ("is 1.92x below 0.5 mrad",
         r"worst adaptive steady_state_error: .*: ([\d.]+)x below it", "1.92"),
        ("(correlation 0.70)", r"with the friction factor ([\d.]+)", "0.70"),
        ("the inertia (0.55)", r"with the inertia factor ([\d.]+)", "0.55"),
        ("(factors 0.78 to 1.25)", r"J3 ([\d.]+) to \S+, f_c3", "0.78"),
        ("(factors 0.78 to 1.25)", r"J3 \S+ to ([\d.]+), f_c3", "1.25"),
        ("so the ratio is 2 at `J3` = 1",
         r"(?m)^\s+1\.00 \|[^|\n]*\|[^|\n]*\|\s+([\d.]+) \|", "2", 0.05),
        ("From 0.60x to 3.0x nominal", r"adaptive error for J3 from ([\d.]+) to", "0.60"),
        ("From 0.60x to 3.0x nominal", r"adaptive error for J3 from \S+ to ([\d.]+) x", "3.0"),
        ("by 30.4x to 112.5x", r"mrad, ([\d.]+)x to \S+x below the linear", "30.4"),
        ("by 30.4x to 112.5x", r"mrad, \S+x to ([\d.]+)x below the linear", "112.5"),
        ("a settled error of 0.125 to 0.566 mrad", r"x nominal: ([\d.]+) to", "0.125"),
        ("a settled error of 0.125 to 0.566 mrad", r"x nominal: \S+ to ([\d.]+) mrad", "0.566"),
        ("the square wave's frequency (0.63 rad/s)", r"(?m)^\s+0\.60 \|[^|\n]*\|\s+([\d.]+) \|",
         "0.63"),
        ("the square wave's frequency (0.63 rad/s)", r"(?m)^\s+3\.00 \|[^|\n]*\|\s+([\d.]+) \|",
         "0.63"),
        ("0.345 mrad at 3x against 0.442 mrad at 1x", r"(?m)^\s+3\.00 \|\s+([\d.]+)", "0.345"),
        ("0.345 mrad at 3x against 0.442 mrad at 1x", r"(?m)^\s+1\.00 \|\s+([\d.]+)", "0.442"),
        ("(13.03 to 21.81 mrad", r"(?m)^\s+0\.40 \|\s+\S+\s+([\d.]+)", "13.03"),
        ("(13.03 to 21.81 mrad", r"(?m)^\s+3\.00 \|\s+\S+\s+([\d.]+)", "21.81"),
        ("rings at 33.30 rad/s and rises to 2.038 mrad",
         r"(?m)^\s+0\.50 \|[^|\n]*\|\s+([\d.]+) \|", "33.30"),
        ("rings at 33.30 rad/s and rises to 2.038 mrad", r"(?m)^\s+0\.50 \|\s+([\d.]+)", "2.038"),
        ("only 7.0x below the linear loop", r"(?m)^\s+0\.50 \|(?:\s+\S+){2}\s+([\d.]+)", "7.0"),
        ("at 12.08 s at 0.45x", r"(?m)^\s+0\.45 \|.*diverges ([\d.]+) s", "12.08"),
        ("5.45 s at 0.4x", r"(?m)^\s+0\.40 \|.*diverges ([\d.]+) s", "5.45"),
        ("2.24 s at 0.3x", r"(?m)^\s+0\.30 \|.*diverges ([\d.]+) s", "2.24"),
        ("1.11 s at 0.2x", r"(?m)^\s+0\.20 \|.*diverges ([\d.]+) s", "1.11"),
        ("still settles to 14.00 mrad", r"(?m)^\s+0\.20 \|\s+\S+\s+([\d.]+)", "14.00"),
        ("below `J3` = 0.574x nominal", r"the design's q_scale at J3 = ([\d.]+) x nominal",
         "0.574"),
        ("(28.4 rad/s at 1x", r"(?m)^\s+1\.00 \|.*\|\s+[+-]\S+\s+([\d.]+)$", "28.4"),
        ("16.0 and 27.7 rad/s", r"linear physics \[rad/s\]: \[([\d.]+)", "16.0"),
        ("16.0 and 27.7 rad/s", r"linear physics \[rad/s\]: \[\S+\s+([\d.]+)\]", "27.7"),
        ("+0.394 1/s at 0.45x", r"past the edge at 0\.45 x: the loop's mode grows at \+([\d.]+)",
         "0.394"),
        ("+3.151 1/s at 0.2x", r"past the edge at 0\.20 x: the loop's mode grows at \+([\d.]+)",
         "3.151"),
        ("(33.6 rad/s)", r"(?m)^\s+0\.50 \|.*\|\s+\+\S+\s+([\d.]+)$", "33.6"),
        ("Below `J3` = 0.327x", r"unstable below J3 = ([\d.]+) x nominal", "0.327"),
        ("(edge ratio 0.000 at 0.2x and 0.3x)",
         r"(?m)^\s+0\.20 \|[^|\n]*\|[^|\n]*\|\s+([\d.]+) \|", "0.000"),
        ("(edge ratio 0.000 at 0.2x and 0.3x)",
         r"(?m)^\s+0\.30 \|[^|\n]*\|[^|\n]*\|\s+([\d.]+) \|", "0.000"),
        ("2.001 times `q_scale` at 1x", r"(?m)^\s+1\.00 \|[^|\n]*\|[^|\n]*\|\s+([\d.]+) \|",
         "2.001"),
        ("5.553 at 3x", r"(?m)^\s+3\.00 \|[^|\n]*\|[^|\n]*\|\s+([\d.]+) \|", "5.553"),
        ("(-0.0942 1/s at 3x)", r"(?m)^\s+3\.00 \|.*\|\s+(-[\d.]+)\s+\S+$", "-0.0942"),
        ("At 0.55x (edge ratio 0.925", r"(?m)^\s+0\.55 \|[^|\n]*\|[^|\n]*\|\s+([\d.]+) \|",
         "0.925"),
        ("predicted growth +0.049 1/s, one e-fold in 20.2 s",
         r"past the edge at 0\.55 x: the loop's mode grows at \+([\d.]+)", "0.049"),
        ("predicted growth +0.049 1/s, one e-fold in 20.2 s",
         r"past the edge at 0\.55 x: .*one e-fold in ([\d.]+) s", "20.2"),
        ("0.131 mrad at the square wave's frequency", r"(?m)^\s+0\.55 \|\s+([\d.]+)", "0.131"),
        ("0.131 mrad at the square wave's frequency",
         r"(?m)^\s+0\.55 \|[^|\n]*\|\s+([\d.]+) \|", "0.63"),
        ("nothing over 160 s either (0.132 mrad)",
         r"0\.55 x over 160 s, f_c3 nominal: settled RMS error ([\d.]+) mrad", "0.132"),
        ("nothing over 160 s either (0.132 mrad)",
         r"0\.55 x over 160 s, f_c3 nominal: .*dominant line ([\d.]+) rad/s", "0.63"),
        ("does not grow over 160 s (2.060 mrad)",
         r"0\.50 x over 160 s, f_c3 nominal: settled RMS error ([\d.]+) mrad", "2.060"),
        ("the linearised mode's e-fold is 5.2 s",
         r"past the edge at 0\.50 x: .*one e-fold in ([\d.]+) s", "5.2"),
        ("the 0.5x run diverges at 20.48 s",
         r"0\.50 x over 160 s, f_c3 = 0: diverges at ([\d.]+) s", "20.48"),
        ("the 0.55x run rings at 32.04 rad/s",
         r"0\.55 x over 160 s, f_c3 = 0: .*dominant line ([\d.]+) rad/s", "32.04"),
        ("the predicted mode's 32.5 rad/s", r"(?m)^\s+0\.55 \|.*\|\s+\+\S+\s+([\d.]+)$", "32.5"),
        ("at about 5 mrad over 160 s",
         r"0\.55 x over 160 s, f_c3 = 0: settled RMS error ([\d.]+) mrad", "5", 0.5),
        ("edge ratio 1.582 at 0.8x", r"(?m)^\s+0\.80 \|[^|\n]*\|[^|\n]*\|\s+([\d.]+) \|", "1.582"),
        ("2.419 at 1.2x", r"(?m)^\s+1\.20 \|[^|\n]*\|[^|\n]*\|\s+([\d.]+) \|", "2.419"),
        ("past it (below 0.574x nominal", r"the design's q_scale at J3 = ([\d.]+) x nominal",
         "0.574"),
        ("1.8 times the design's `q_scale` at half the load",
         r"J_l = 0\.5 x nominal[\s\S]*?edge / value = ([\d.]+)\)", "1.8"),
        ("2.01 at the nominal load", r"J_l = 1 x nominal[\s\S]*?edge / value = ([\d.]+)\)", "2.01"),
        ("2.38 at twice the load", r"J_l = 2 x nominal[\s\S]*?edge / value = ([\d.]+)\)", "2.38"),
        ("No run diverges", r"diverged: (\d+) of 40", "0"),
        ("0.0177 to 0.0199 rad", r"(?m)^\s+rms_error\s+\+([\d.]+)", "0.0177"),
        ("(4.85x to 5.38x smaller", r"linear / adaptive rms_error on the same plant: ([\d.]+)x",
         "4.85"),
        ("(6.43x to 6.90x smaller)", r"rms_error_last_5s on the same plant: ([\d.]+)x", "6.43"),
    ],
}


def _text(nb) -> str:
    return " ".join(" ".join(c.source.split()) for c in nb.cells if c.cell_type == "markdown")


def _printed(nb) -> str:
    out = []
    for cell in nb.cells:
        for o in cell.get("outputs", []) if cell.cell_type == "code" else []:
            if o.get("output_type") == "stream":
                out.append(o.get("text", ""))
            elif "text/plain" in o.get("data", {}):
                out.append(o["data"]["text/plain"])
    return "\n".join(out)


def _tolerance(stated: str) -> float:
    digits = stated.split(".")[1] if "." in stated else ""
    return 10.0 ** -len(digits)


def test_there_are_notebooks_and_each_has_key_outputs():
    assert {p.stem for p in NOTEBOOKS} == set(KEY_OUTPUTS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") and c.get("execution_count") is None
               for c in nb.cells if c.cell_type == "code"), f"{path.name}: clear its outputs"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_every_key_statement_is_in_the_text(path):
    text = _text(nbformat.read(path, as_version=4))
    missing = [s for s, *_ in KEY_OUTPUTS[path.stem] if " ".join(s.split()) not in text]
    assert not missing, f"{path.name} no longer states: {missing}"


@pytest.mark.slow  # reads the notebooks the docs build executed
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_prints_what_its_text_states(path, built_docs):
    printed = _printed(nbformat.read(built_docs.notebook(path.stem), as_version=4))
    wrong = []
    for statement, pattern, stated, *tol in KEY_OUTPUTS[path.stem]:
        m = re.search(pattern, printed)
        if m is None:
            wrong.append(f"{statement!r}: no output matches {pattern!r}")
            continue
        got = m.group(1)
        try:
            ok = abs(float(got) - float(stated)) <= (tol[0] if tol else _tolerance(stated))
        except ValueError:
            ok = got == stated
        if not ok:
            wrong.append(f"{statement!r}: the notebook prints {got}")
    assert not wrong, f"{path.name}: text and output disagree:\n" + "\n".join(wrong)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_uses_only_public_names(path):
    import ast
    import importlib

    nb = nbformat.read(path, as_version=4)
    private = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        for node in ast.walk(ast.parse(cell.source)):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("adaug"):
                public = getattr(importlib.import_module(node.module), "__all__", ())
                private += [f"{node.module}.{a.name}" for a in node.names
                            if a.name not in public]
            elif isinstance(node, ast.Import):
                private += [a.name for a in node.names
                            if a.name.startswith("adaug.") and a.name.count(".") > 1]
    assert not private, f"{path.name} reaches past the public API: {private}"
