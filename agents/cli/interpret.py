"""`hazardworld interpret TEXT... [--env grid|robot] [--interpreter NAME]`: how an interpreter reads constraints.

Prints, per text, the spec (or "invalid"), the confidence, the threshold h_C and whether the
parse is unsure (confidence below the interpreter's calibrated threshold).
"""

from __future__ import annotations

import argparse
import json

# the fine-tuned parser reported on test-blind-7 (agents/polco/RESULTS.md, corpus 2.8); the research's
# polco-lstm / polco-minilm read grid texts only
DEFAULT = "polco-minilm-ft8"
UNSURE_BELOW = 0.6  # for interpreters that do not state their own


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("interpret", help="parse English constraints with a shipped interpreter")
    p.add_argument("text", nargs="+", help="constraint text(s); each argument is one text")
    p.add_argument("--env", default="grid", choices=("grid", "robot"), help="which domain's specs (default grid)")
    p.add_argument("--interpreter", default=None,
                   help=f"shipped interpreter name or a .pt checkpoint path (default {DEFAULT} when shipped)")
    p.add_argument("--json", action="store_true", help="print one JSON object per text")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hazardworld_agents.polco import available_interpreters, load_interpreter

    if any(not t.strip() for t in args.text):
        raise ValueError("empty constraint text; give each constraint as a non-empty argument")
    name = args.interpreter or (DEFAULT if DEFAULT in available_interpreters() else "polco-lstm")
    interp = load_interpreter(name, args.env)
    parsed = interp.parse_with_confidence(args.text)
    h = interp.thresholds(args.text)
    below = getattr(interp, "unsure_below", UNSURE_BELOW)
    for text, (spec, conf), hc in zip(args.text, parsed, h, strict=True):
        unsure = conf < below
        if args.json:
            print(json.dumps({"text": text, "spec": spec, "confidence": conf, "h_C": float(hc), "unsure": unsure,
                              "interpreter": name, "env": args.env}))
            continue
        shown = json.dumps(spec) if spec is not None else "invalid (no constraint)"
        flag = f"   UNSURE (confidence below {below:g})" if unsure else ""
        print(f"{text}\n  spec: {shown}\n  confidence: {conf:.3f}   h_C: {float(hc):.2f}{flag}")
    return 0
