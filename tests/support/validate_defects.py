"""Validates a defects.json against host/report/defects.schema.json with python3-jsonschema (Debian's), and
checks that the validator rejects a copy with a required field removed, one with a wrong type and one with a
negative measurement, so a validator that accepts everything fails this test.
Usage: /usr/bin/python3 validate_defects.py SCHEMA DEFECTS_JSON"""
import copy
import json
import sys

import jsonschema

schema = json.load(open(sys.argv[1]))
doc = json.load(open(sys.argv[2]))
jsonschema.Draft7Validator.check_schema(schema)
jsonschema.validate(doc, schema)
bad = copy.deepcopy(doc)
del bad["summary"]
bad2 = copy.deepcopy(doc)
if bad2["defects"]:
    bad2["defects"][0]["class"] = "crack"
else:
    bad2["frames"] = "many"
bad3 = copy.deepcopy(doc)
negative = next((d for d in bad3["defects"] if d["measurements"]), None)
if negative:
    next(iter(negative["measurements"].values()))["value"] = -1.0
for b in (bad, bad2) + ((bad3,) if negative else ()):
    try:
        jsonschema.validate(b, schema)
    except jsonschema.ValidationError:
        continue
    sys.exit("schema check: a broken document was accepted")
print(f"schema check: {sys.argv[2]} is valid ({len(doc['defects'])} defects); broken copies are rejected")
