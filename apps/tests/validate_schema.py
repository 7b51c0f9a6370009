#!/usr/bin/env python3
"""Validates every scene file, and every variant of it (its JSON-pointer patches applied), against
docs/scene_format.schema.json. Exit 77 (CTest: skipped) when python3-jsonschema is not installed."""
import copy, json, sys, pathlib
try:
    import jsonschema
except ImportError:
    print("python3-jsonschema is not installed: skipped")
    sys.exit(77)

def set_pointer(doc, pointer, value):
    parts = [p.replace("~1", "/").replace("~0", "~") for p in pointer.split("/")[1:]]
    node = doc
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node.setdefault(p, {})
    if isinstance(node, list):
        node[int(parts[-1])] = value
    else:
        node[parts[-1]] = value

schema = json.load(open(sys.argv[1]))
validator = jsonschema.Draft202012Validator(schema)
bad = 0
for f in sys.argv[2:]:
    doc = json.load(open(f))
    docs = {"": doc}
    for name, v in doc.get("variants", {}).items():
        d = copy.deepcopy(doc)
        d.pop("variants")
        for p, value in v.get("set", {}).items():
            set_pointer(d, p, value)
        docs[name] = d
    for name, d in docs.items():
        errors = list(validator.iter_errors(d))
        for e in errors:
            print(f"{f} {name or '(base)'}: /{'/'.join(map(str, e.absolute_path))}: {e.message}")
        bad += len(errors)
        print(f"{pathlib.Path(f).name} {name or '(base)'}: {'valid' if not errors else 'INVALID'}")
sys.exit(1 if bad else 0)
