#!/usr/bin/env python3
"""Mutation-fuzz campaign over the CLI's input readers (issue 16, decision 78).

For every input kind (problem, mission, study, design = DESIGN.json, reference = REF.csv) it
writes N mutants of the seed files, runs the Release CLI on each one with a timeout and tallies:
  crashes (killed by a signal), exit codes other than 0/2/3, hangs (timeout), sanitizer reports
  (AddressSanitizer / "runtime error:" in stderr, for a sanitizer build of the CLI), and the
  share of exit-2 messages in the full one-line form `FILE:LINE: field: value: rule`.

  scripts/fuzz-campaign.py --cli build/bin/tubewalk --seeds DIR --count 10000 --out OUT

DIR holds design/*.json and reference/*.csv seeds (tests/fuzz/seeds); the YAML seeds come from
examples/. Each mutant is checked with `tubewalk check --kind K` (loads exactly as the commands
do, runs nothing); one design mutant in --deep also goes through `tubewalk sets` (LPs). Failing
inputs are kept in OUT/findings/. Deterministic for a given --seed.
"""
import argparse
import concurrent.futures as cf
import json
import os
import random
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

INTERESTING = [
    "0", "-0", "1", "-1", "1e308", "-1e308", "1e999", "-1e999", "1e-320", "2147483648", "-2147483649",
    "9223372036854775808", "4294967296", "2000000000", "0x10", "1e12", "1e300", "nan", "inf", "-inf", ".inf",
    "null", "true", "false", "\"1\"", "'2'", "[]", "{}", "[1]", "[null]", "\"\"", "1.5", "-0.5", "3.0e-5",
    "\u202e", "\u0000", "\x07", "~", "!!str 1",
]
NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
FULL_FORM = re.compile(r"^error: [^\n:]+:\d+: (.+)$")


VALUES = ["[]", "{}", "[1, 2]", "{a: 1}", "{x: 1, x: 2}", "null", "~", "\"x\"", "-", "!!binary AA==", "!!int 3",
          "&a 1", "*a", "*undefined", "? [1]", "|\n  block", ">-", "[[[[1]]]]", "1e-400", "-0.0", "0.1e+1"]


def alias_bomb(rng: random.Random) -> bytes:
    """A YAML value whose aliases expand to 10^k nodes (a reader that walks it blindly hangs)."""
    k = rng.randint(3, 12)
    chain = ["&b0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"] + [f"&b{i} [" + ", ".join([f"*b{i - 1}"] * 10) + "]" for i in range(1, k)]
    return ("[" + ", ".join(chain) + f", *b{k - 1}]").encode()


def mutate(data: bytes, rng: random.Random, kind: str, donors=()) -> bytes:
    """One to four random edits of the text."""
    b = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(17)
        if not b:
            b = bytearray(b"x")
        i = rng.randrange(len(b))
        if op in (0, 1, 2):  # replace a number token by an interesting value
            nums = list(NUMBER.finditer(bytes(b)))
            if nums:
                m = rng.choice(nums)
                b[m.start():m.end()] = rng.choice(INTERESTING).encode("utf-8", "surrogatepass")
        elif op == 3:  # flip a byte
            b[i] = rng.randrange(256)
        elif op == 4:  # insert interesting text
            b[i:i] = rng.choice(INTERESTING).encode()
        elif op == 5:  # delete a range
            j = min(len(b), i + rng.randint(1, 64))
            del b[i:j]
        elif op == 6:  # duplicate a line (duplicate keys, extra rows)
            lines = bytes(b).split(b"\n")
            k = rng.randrange(len(lines))
            lines.insert(k, lines[k])
            b = bytearray(b"\n".join(lines))
        elif op == 7:  # drop a line
            lines = bytes(b).split(b"\n")
            if len(lines) > 1:
                del lines[rng.randrange(len(lines))]
            b = bytearray(b"\n".join(lines))
        elif op == 8:  # swap two lines
            lines = bytes(b).split(b"\n")
            k, l = rng.randrange(len(lines)), rng.randrange(len(lines))
            lines[k], lines[l] = lines[l], lines[k]
            b = bytearray(b"\n".join(lines))
        elif op == 9:  # truncate
            del b[i:]
        elif op == 10:  # deep nesting
            depth = rng.choice([10, 70, 1000, 100000])
            b[i:i] = (b"[" * depth) + (b"]" * depth if rng.random() < 0.5 else b"")
        elif op == 11:  # invalid UTF-8 / control characters
            b[i:i] = rng.choice([b"\xff", b"\xc3", b"\xed\xa0\x80", b"\x00", b"\x1b[31m", "\u202e".encode()])
        elif op == 12:  # remove a list element (sizes)
            s = bytes(b)
            commas = [m.start() for m in re.finditer(rb",", s)]
            if commas:
                c = rng.choice(commas)
                j = c + 1
                while j < len(s) and s[j] not in b",]\n":
                    j += 1
                del b[c:j]
        elif op == 14:  # the value after a `key:` / `"key":` replaced by another type or a YAML construct
            s = bytes(b)
            seps = [m.end() for m in re.finditer(rb"(?m)[\w\"]\s*:\s", s)]
            if seps:
                k = rng.choice(seps)
                j = k
                while j < len(s) and s[j] not in b",}\n":
                    j += 1
                val = alias_bomb(rng) if kind not in ("design", "reference") and rng.random() < 0.2 else rng.choice(VALUES).encode()
                b[k:j] = val
        elif op == 15:  # cross-over: a line of another seed of the same kind
            if donors:
                lines = bytes(b).split(b"\n")
                dl = rng.choice(donors).split(b"\n")
                lines.insert(rng.randrange(len(lines) + 1), rng.choice(dl))
                b = bytearray(b"\n".join(lines))
        elif op == 16:  # a CSV field or JSON array entry emptied / doubled
            s = bytes(b)
            commas = [m.start() for m in re.finditer(rb",", s)]
            if commas:
                c = rng.choice(commas)
                b[c:c + 1] = b",," if rng.random() < 0.5 else b", ,"
        else:  # long value
            b[i:i] = b"9" * rng.choice([400, 5000, 100000])
    return bytes(b)


def classify(rc, stderr: str, timed_out: bool):
    if timed_out:
        return "hang"
    if "AddressSanitizer" in stderr or "runtime error:" in stderr or "LeakSanitizer" in stderr:
        return "sanitizer"
    if rc < 0:
        return "crash"
    if rc not in (0, 2, 3):
        return "bad_exit"
    return "ok"


def full_form(stderr: str) -> bool:
    """`error: FILE:LINE: field: value: rule` (three ': '-separated parts after FILE:LINE)."""
    for line in stderr.splitlines():
        if line.startswith("error: "):
            m = FULL_FORM.match(line)
            return bool(m) and len(m.group(1).split(": ")) >= 3 and len(line) <= 2100
    return False


def run(cmd, timeout, env, want_stdout=False):
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE if want_stdout else subprocess.DEVNULL,
                           stderr=subprocess.PIPE, timeout=timeout, env=env)
        err = p.stderr.decode("utf-8", "replace")
        if want_stdout:
            err = (p.stdout.decode("utf-8", "replace"), err)
        return p.returncode, err, False, time.monotonic() - t0
    except subprocess.TimeoutExpired as e:
        err = (e.stderr or b"").decode("utf-8", "replace")
        return None, (("", err) if want_stdout else err), True, time.monotonic() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default=str(ROOT / "build/bin/tubewalk"))
    ap.add_argument("--seeds", default=str(ROOT / "tests/fuzz/seeds"))
    ap.add_argument("--count", type=int, default=10000, help="mutants per kind")
    ap.add_argument("--kinds", default="problem,mission,study,design,reference")
    ap.add_argument("--timeout", type=float, default=10.0)
    ap.add_argument("--jobs", type=int, default=1, help="parallel CLI processes (the shared machine: 1)")
    ap.add_argument("--seed", type=int, default=16)
    ap.add_argument("--batch", type=int, default=40, help="files per `tubewalk check` process")
    ap.add_argument("--deep", type=int, default=50, help="every Nth design mutant also runs `tubewalk sets` (0: never)")
    ap.add_argument("--out", default="fuzz-campaign-out")
    a = ap.parse_args()

    out = Path(a.out).resolve()
    if out.exists():
        shutil.rmtree(out)
    work = out / "work"
    (out / "findings").mkdir(parents=True)
    # Layout that keeps the seeds' relative paths valid: work/{problems,missions,studies}.
    for d in ("problems", "missions", "studies", "models"):  # models: problems name ../models/*.yaml
        if (ROOT / "examples" / d).is_dir():
            shutil.copytree(ROOT / "examples" / d, work / d)
    seeds = {
        "problem": sorted((ROOT / "examples/problems").glob("*.yaml")),
        "mission": sorted((ROOT / "examples/missions").glob("*.yaml")),
        "study": sorted((ROOT / "examples/studies").glob("*.yaml")),
        "design": sorted(Path(a.seeds, "design").glob("*.json")),
        "reference": sorted(Path(a.seeds, "reference").glob("*.csv")),
    }
    where = {"problem": work / "problems", "mission": work / "missions", "study": work / "studies",
             "design": work / "design", "reference": work / "reference"}
    for d in where.values():
        d.mkdir(parents=True, exist_ok=True)
    ref_design = sorted(Path(a.seeds, "design").glob("*.json"))
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="print_stacktrace=1")

    report = {"cli": a.cli, "count": a.count, "timeout_s": a.timeout, "seed": a.seed, "kinds": {}}
    for kind in a.kinds.split(","):
        # Seeds are files the CLI accepts as this kind: a file that is not one (examples/studies
        # holds the studies' base problem) would only give mutants rejected at the first key.
        kept = []
        for p in seeds[kind]:
            staged = where[kind] / p.name
            if not staged.exists():
                shutil.copy(p, staged)
            rc, err, _, _ = run([a.cli, "check", "--kind", kind, str(staged)], a.timeout, env)
            if rc == 0:
                kept.append(p)
            else:
                print(f"{kind}: seed {p.name} is not a valid {kind} file, not used: {err.strip()[:200]}", file=sys.stderr)
        report.setdefault("seeds", {})[kind] = [p.name for p in kept]
        seeds[kind] = kept
        if not seeds[kind]:
            print(f"{kind}: no seeds, skipped", file=sys.stderr)
            continue
        rng = random.Random(f"{a.seed}-{kind}")
        texts = [p.read_bytes() for p in seeds[kind]]
        ext = {"design": ".json", "reference": ".csv"}.get(kind, ".yaml")
        files = []
        for i in range(a.count):
            f = where[kind] / f"m{i:05d}{ext}"
            f.write_bytes(mutate(rng.choice(texts), rng, kind, texts))
            files.append(f)
        # Batches of --batch files per process for speed; any anomaly of a batch (exit code not
        # 0/2, signal, timeout, sanitizer text, a file without a result line) re-runs each of its
        # files alone, so every figure below is per file and per process of its own.
        batches = []
        for k in range(0, len(files), a.batch):
            extra = ["--design", str(ref_design[0])] if kind == "reference" and ref_design and rng.random() < 0.5 else []
            batches.append((files[k:k + a.batch], extra))
        singles = []
        if kind == "design" and a.deep:
            singles += [(f, [a.cli, "sets", str(f)]) for f in files[::a.deep]]
        tally = {"runs": 0, "ok": 0, "crash": 0, "bad_exit": 0, "hang": 0, "sanitizer": 0,
                 "exit": {}, "exit2": 0, "exit2_full_form": 0, "max_message_bytes": 0, "max_seconds": 0.0,
                 "processes": 0, "batches_rerun": 0}
        examples = []

        def record(f, cmd, rc, err, to, secs):
            c = classify(rc, err, to)
            tally["runs"] += 1
            tally[c] += 1
            tally["max_seconds"] = max(tally["max_seconds"], secs)
            key = "timeout" if to else str(rc)
            tally["exit"][key] = tally["exit"].get(key, 0) + 1
            for line in err.splitlines():
                if line.startswith("error: "):
                    tally["max_message_bytes"] = max(tally["max_message_bytes"], len(line.encode()))
            if rc == 2:
                tally["exit2"] += 1
                if full_form(err):
                    tally["exit2_full_form"] += 1
                elif len(examples) < 20:
                    examples.append(err.splitlines()[0][:300] if err else "(no message)")
            if c != "ok":
                keep = out / "findings" / f"{kind}-{c}-{f.name}"
                shutil.copy(f, keep)
                keep.with_suffix(keep.suffix + ".txt").write_text(" ".join(cmd) + f"\nrc {rc}\n" + err[-4000:])

        def run_batch(batch):
            fs, extra = batch
            cmd = [a.cli, "check", "--kind", kind] + extra + [str(f) for f in fs]
            rc, err, to, secs = run(cmd, a.timeout * len(fs), env, want_stdout=True)
            out_text, err_text = err
            results = {}
            for line in out_text.splitlines():
                for f in fs:
                    p = str(f) + ": "
                    if line.startswith(p):
                        results[str(f)] = line[len(p):]
            sane = (not to and rc in (0, 2) and len(results) == len(fs) and classify(rc, err_text, False) == "ok")
            if sane:
                return [("batch", f, cmd, 0 if results[str(f)].startswith("ok") else 2,
                         "" if results[str(f)].startswith("ok") else results[str(f)], False, secs / len(fs))
                        for f in fs]
            outs = []
            for f in fs:
                c1 = [a.cli, "check", "--kind", kind] + extra + [str(f)]
                r1, e1, t1, s1 = run(c1, a.timeout, env)
                outs.append(("single", f, c1, r1, e1, t1, s1))
            return outs

        def run_single(item):
            f, cmd = item
            rc, err, to, secs = run(cmd, a.timeout, env)
            return [("single", f, cmd, rc, err, to, secs)]

        t0 = time.monotonic()
        with cf.ThreadPoolExecutor(max_workers=a.jobs) as ex:
            futs = [ex.submit(run_batch, b) for b in batches] + [ex.submit(run_single, s1) for s1 in singles]
            for fut in cf.as_completed(futs):
                res = fut.result()
                tally["processes"] += 1 if res and res[0][0] == "batch" else len(res)
                if res and res[0][0] == "single" and len(res) > 1:
                    tally["batches_rerun"] += 1
                for _, f, cmd, rc, err, to, secs in res:
                    record(f, cmd, rc, err, to, secs)
        tally["seconds"] = round(time.monotonic() - t0, 1)
        tally["full_form_share"] = (tally["exit2_full_form"] / tally["exit2"]) if tally["exit2"] else 1.0
        tally["not_full_form_examples"] = examples
        report["kinds"][kind] = tally
        print(json.dumps({kind: {k: v for k, v in tally.items() if k != "not_full_form_examples"}}), flush=True)
        (out / f"{kind}.json").write_text(json.dumps(tally, indent=2))
        for f in files:  # the mutants only: the seeds' neighbours stay for the next kinds
            f.unlink()
    (out / "report.json").write_text(json.dumps(report, indent=2))
    bad = sum(t["crash"] + t["bad_exit"] + t["hang"] + t["sanitizer"] for t in report["kinds"].values())
    print(f"report: {out / 'report.json'}; findings: {bad}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
