"""The package agrees with the command line on the same inputs, bit for bit: both run the same
library code, and the CLI writes the shortest decimal that reads back to the same float."""

import csv
import json
import subprocess

import numpy as np

import hunting


def run(cli, *args):
    out = subprocess.run([cli, *args], check=True, capture_output=True, text=True)
    return out.stdout


def result(cli, *args):
    """The command's own result in its `--json` summary (schema hunting-summary/1)."""
    return json.loads(run(cli, *args, "--json"))["result"]


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def test_simulate_matches_the_cli(cli, tmp):
    out = tmp / "sim.csv"
    run(cli, "simulate", "--speed", "12", "--duration", "3", "--every", "0.05",
        "--out", str(out))
    rows = read_csv(out)
    s = hunting.simulate(12.0, 3.0, every=0.05)
    t = np.array([float(r["t"]) for r in rows])
    x = np.array([[float(r[n]) for n in ("x1", "x2", "x3", "x4")] for r in rows])
    assert np.array_equal(t, s.t)
    assert np.array_equal(x, s.x)


def test_simulate_with_overrides_matches_the_cli(cli, tmp):
    out = tmp / "sim.csv"
    run(cli, "simulate", "--speed", "20", "--duration", "2", "--set", "k2=100000",
        "--transient", "1", "--method", "dop853", "--out", str(out))
    rows = read_csv(out)
    s = hunting.simulate(20.0, 2.0, transient=1.0, method="dop853", k2=1e5)
    x = np.array([[float(r[n]) for n in ("x1", "x2", "x3", "x4")] for r in rows])
    assert np.array_equal(x, s.x)


def test_sweep_matches_the_cli(cli, tmp):
    out = tmp / "sweep.csv"
    run(cli, "sweep", "--speed", "10.1:10.4", "--points", "4", "--transient", "100",
        "--record", "30", "--quiet", "--out", str(out))
    rows = read_csv(out)
    df = hunting.sweep((10.1, 10.4), points=4, transient=100.0, record=30,
                       progress=False).to_pandas()
    assert len(rows) == len(df)
    for col in ("speed", "x1", "x3", "x4", "t"):
        assert np.array_equal([float(r[col]) for r in rows], df[col].to_numpy()), col
    for col in ("direction", "extremum", "contacts"):
        assert [r[col] for r in rows] == list(df[col]), col
    assert [int(r["return_index"]) for r in rows] == list(df["return_index"])


def test_hopf_and_eigen_match_the_cli(cli):
    h = result(cli, "hopf")
    p = hunting.hopf()
    assert h["value"] == p.speed and h["period"] == p.period and h["omega"] == p.omega
    e = result(cli, "eigen", "--speed", "11")
    q = hunting.eigen(11.0)
    assert [v["re"] for v in e["eigenvalues"]] == list(q.eigenvalues.real)
    assert [v["im"] for v in e["eigenvalues"]] == list(q.eigenvalues.imag)


def test_bogie_hopf_matches_the_cli(cli):
    h = result(cli, "hopf", "--model", "bogie")
    assert h["value"] == hunting.hopf(model="bogie").speed


def test_section_and_return_map_match_the_cli(cli, tmp):
    out = tmp / "sec.csv"
    run(cli, "section", "--speed", "12", "--points", "15", "--transient", "50",
        "--out", str(out))
    rows = read_csv(out)
    df = hunting.section(12.0, points=15, transient=50.0).to_pandas()
    assert np.array_equal([float(r["x1"]) for r in rows], df["x1"].to_numpy())
    assert [r["direction"] for r in rows] == list(df["extremum"])
    out = tmp / "rm.csv"
    run(cli, "return-map", "--speed", "12", "--points", "15", "--transient", "50",
        "--out", str(out))
    rows = read_csv(out)
    rm = hunting.return_map(12.0, points=15, transient=50.0)
    assert np.array_equal([float(r["x1_n"]) for r in rows], rm.x_n)
    # The CLI writes a missing interval as NaN (docs/outputs.md: one spelling of missing).
    assert [None if r["interval"] == "NaN" else r["interval"] for r in rows] == rm.interval


def test_lyapunov_matches_the_cli(cli):
    args = ["--transient", "50", "--align", "10", "--duration", "100", "--segments", "4"]
    j = result(cli, "lyapunov", "--speed", "12", *args)
    ly = hunting.lyapunov(12.0, transient=50.0, align=10.0, duration=100.0, segments=4)
    assert j["spectrum"]["exponents"] == list(ly.exponents)


def test_symbolic_matches_the_cli(cli):
    j = result(cli, "symbolic", "--up-to", "12")
    r = hunting.symbolic(up_to=12)
    assert j["entropy"] == r.entropy
    assert [str(x["trace"]) for x in j["rows"]] == [str(x.trace) for x in r.rows]
