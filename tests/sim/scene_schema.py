#!/usr/bin/env python3
"""`qocsim schema` against an independent validator (python3-jsonschema): every shipped scene
validates, and scenes with a wrong type, an unknown key, a duration without its unit or a name
that is not one are rejected. Usage: scene_schema.py QOCSIM_BINARY ASSETS_DIR"""
import copy
import glob
import json
import subprocess
import sys

import jsonschema
import yaml

qocsim, assets = sys.argv[1], sys.argv[2]
schema = json.loads(subprocess.run([qocsim, "schema"], check=True, capture_output=True,
                                   text=True).stdout)
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)

scenes = sorted(glob.glob(assets + "/scenes/*.yaml"))
assert len(scenes) >= 8, scenes
for path in scenes:
    with open(path) as f:
        scene = yaml.safe_load(f)
    errors = [e.message for e in validator.iter_errors(scene)]
    assert not errors, f"{path}: {errors}"
    # qocsim itself reads it (the schema is not stricter than the reader on shipped scenes).
    subprocess.run([qocsim, "validate", path], check=True, capture_output=True)

with open(assets + "/scenes/paper_d1.yaml") as f:
    base = yaml.safe_load(f)
bad = {
    "a count that is text": ("robots", "count", "many"),
    "a count below 2": ("robots", "count", 1),
    "an unknown key": ("robots", "colour", "red"),
    "a duration without its unit": ("network", "period", 10),
    "a layout that is not one": ("robots", "layout", "spiral"),
    "a reliability above 1": ("network", "q_ul", 1.5),
}
for what, (section, key, value) in bad.items():
    scene = copy.deepcopy(base)
    scene.setdefault(section, {})[key] = value
    assert list(validator.iter_errors(scene)), f"{what} passed the schema"
print(f"scene schema: {len(scenes)} shipped scenes valid, {len(bad)} bad ones rejected")
