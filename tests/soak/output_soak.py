#!/usr/bin/env python3
"""Soak test of qocsim's outputs: randomised commands (scenes, flags, kills at random instants,
concurrent pairs into one target, user files put into targets) with every output checked whole or
absent and no user file lost.

    tests/soak/output_soak.py QOCSIM_BINARY [COMMANDS] [SEED]

Prints one line of counts and exits 1 on the first broken invariant (naming it)."""
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time

SCENE = ("robots:\n  count: 6\n  model: {model}\n  square: 6\ncontroller:\n  kappa: 2\n"
         "scheduler:\n  table_runs: 3\nsimulation:\n  horizon: {horizon}s\n")
SPEC = ("base: {scene}\naxes:\n  - key: controller.kappa\n    values: [1, 2]\n"
        "seeds: [1, 2, 3]\n")


def fail(message):
    print("soak: FAILED: " + message)
    sys.exit(1)


def listed(target):
    with open(os.path.join(target, ".qocsim-output")) as f:
        return {line.rstrip("\n") for line in f if line.strip() and not line.startswith("#")}


def check_whole(target, user_files):
    """The target is absent, or exactly a published output plus the user's files, each whole."""
    if not os.path.exists(target):
        return "absent"
    files = set()
    for root, _, names in os.walk(target):
        for n in names:
            files.add(os.path.relpath(os.path.join(root, n), target))
    mine = {os.path.relpath(p, target) for p in user_files if p.startswith(target + "/")}
    if files == mine:
        return "user only"
    if ".qocsim-output" not in files:
        fail(f"{target} holds {sorted(files - mine)} without a marker")
    expected = listed(target) | {".qocsim-output"} | mine
    if files != expected:
        fail(f"{target}: files {sorted(files ^ expected)} differ from its marker")
    for name in files - mine:
        path = os.path.join(target, name)
        if name.endswith(".json"):
            with open(path) as f:
                json.load(f)  # raises on a cut file
        elif name.endswith(".csv"):
            with open(path) as f:
                widths = {line.count(",") for line in f if line.strip()}
            if len(widths) > 2:  # a header and rows may differ (sweep.csv); a cut row would not
                fail(f"{path} has rows of {sorted(widths)} commas")
    return "whole"


def main():
    binary = sys.argv[1]
    commands = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 1)
    work = tempfile.mkdtemp(prefix="qocsim_soak_")
    scenes = []
    for model in ("ideal", "rigid"):
        for horizon in ("0.2", "1"):
            path = os.path.join(work, f"scene_{model}_{horizon}.yaml")
            with open(path, "w") as f:
                f.write(SCENE.format(model=model, horizon=horizon))
            scenes.append(path)
    spec = os.path.join(work, "spec.yaml")
    with open(spec, "w") as f:
        f.write(SPEC.format(scene=scenes[0]))
    targets = [os.path.join(work, "out", f"t{k}") for k in range(4)]
    user_files = {}  # path -> content: must survive every command
    counts = {"ok": 0, "refused": 0, "failed": 0, "killed": 0, "interrupted": 0, "pairs": 0,
              "user": 0}

    def command(target):
        kind = rng.choice(["run", "run", "frames", "video", "table", "sweep"])
        scene = rng.choice(scenes)
        if kind == "run":
            return [binary, "run", scene, "--out", target, "--fps", "10"]
        if kind == "frames":
            return [binary, "run", scene, "--out", target, "--fps", "5", "--size", "64x36",
                    "--frames", os.path.join(target, "frames")]
        if kind == "video":
            return [binary, "run", scene, "--out", target, "--fps", "10", "--size", "64x36",
                    "--video", os.path.join(target, "v.mp4")]
        if kind == "table":
            return [binary, "table", "--curve", "deterministic", "--robots", "6", "--out", target]
        return [binary, "sweep", spec, "--out", target]

    for step in range(commands):
        target = rng.choice(targets)
        action = rng.random()
        if action < 0.08 and os.path.isdir(target):  # the user leaves a note in an output
            note = os.path.join(target, f"note_{step}.txt")
            with open(note, "w") as f:
                f.write(f"note {step}")
            user_files[note] = f"note {step}"
            counts["user"] += 1
        elif action < 0.25:  # ... and takes it away again
            for note in [p for p in user_files if p.startswith(target + "/")]:
                os.remove(note)
                del user_files[note]
        cmd = command(target)
        if "sweep" in cmd:  # a sweep directory is its own kind: keep it apart from outputs
            cmd[-1] = target + "_sweep"
        procs = [subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
        if rng.random() < 0.15:  # a concurrent pair into one target
            procs.append(subprocess.Popen(cmd,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            counts["pairs"] += 1
        kill = rng.random()
        if kill < 0.3:
            time.sleep(rng.uniform(0, 0.12))
            sig = signal.SIGKILL if kill < 0.18 else signal.SIGTERM
            for p in procs:
                p.send_signal(sig)
        for p in procs:
            code = p.wait(timeout=300)
            if code == 0:
                counts["ok"] += 1
            elif code == 2:
                counts["refused"] += 1
            elif code in (-signal.SIGKILL, 137):
                counts["killed"] += 1
            elif code in (-signal.SIGTERM, 143):
                counts["interrupted"] += 1
            elif code == 1:
                counts["failed"] += 1
            else:
                fail(f"{' '.join(cmd)} exited {code}")
        for t in targets:
            check_whole(t, user_files)
        for path, content in user_files.items():
            if not os.path.exists(path):
                fail(f"user file {path} was deleted (step {step}: {' '.join(cmd)})")
            with open(path) as f:
                if f.read() != content:
                    fail(f"user file {path} was changed")
    # The litter of killed runs goes with the next command into the same place.
    for note in list(user_files):
        os.remove(note)
    for t in targets:
        subprocess.run([binary, "table", "--curve", "deterministic", "--robots", "6", "--out", t],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        if check_whole(t, {}) != "whole":
            fail(f"{t} is not a whole output after a clean run")
    litter = [n for n in os.listdir(os.path.join(work, "out")) if ".staging." in n or ".tmp." in n]
    if litter:
        fail(f"litter left: {litter}")
    print("soak: {} commands: {ok} ok, {refused} refused (exit 2), {failed} failed (exit 1), {killed} killed with SIGKILL, "
          "{interrupted} with SIGTERM, {pairs} concurrent pairs, {user} user files, all kept; "
          "every output whole or absent".format(commands, **counts))


if __name__ == "__main__":
    main()
