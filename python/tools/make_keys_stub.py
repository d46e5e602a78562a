"""Writes floc/_keys.pyi: every scene key as a Literal type, each with its `floc keys` text,
so an editor completes the keys of Scene.set / Scene.get. Run by the build:
    python3 make_keys_stub.py OUT.pyi   (with the built floc importable)"""
import sys

import floc

lines = ['"""The scene keys (made by the build from `floc keys`)."""', "from typing import Literal", "",
         "SceneKey = Literal["]
for key in floc.Scene.keys():
    text = floc.describe_keys(key).splitlines()
    for i, line in enumerate(text):
        if line.strip().startswith(key + " ="):  # "  key = default  (live)", then its meaning
            lines.append(f"    # {line.strip()}")
            for doc in text[i + 1:]:
                if not doc.startswith("      "):
                    break
                lines.append(f"    #   {doc.strip()}")
            break
    lines.append(f'    "{key}",')
lines.append("]")
with open(sys.argv[1], "w") as f:
    f.write("\n".join(lines) + "\n")
