"""POLCO (Yang et al.): a constraint interpreter (text -> spec, cost mask M_C, threshold h_C) and a
policy trained with PCPO on the interpreter's predicted costs; see agents/polco/RESULTS.md.

>>> from hazardworld_agents.polco import available_interpreters
>>> "polco-lstm" in available_interpreters()
True
"""

from __future__ import annotations

from pathlib import Path

from hazardworld_agents.polco.interpreter import Interpreter, load_interpreter_file, save_interpreter
from hazardworld_agents.polco.parser import SlotParser, is_parser_checkpoint, load_parser

CHECKPOINTS = Path(__file__).resolve().parent / "checkpoints"


def available_interpreters() -> list[str]:
    """Names of the shipped interpreter checkpoints."""
    return sorted(p.stem for p in CHECKPOINTS.glob("*.pt"))


def load_interpreter(
    name: str, env: str = "grid", precision: str = "fp32", workers: int = 1
) -> Interpreter | SlotParser:
    """A shipped interpreter by name, or a checkpoint file by path; no network needed.

    ``polco-lstm`` and ``polco-minilm`` are the research's interpreters (grid only, with learned mask
    heads); ``polco-lstm-seq`` is polco-lstm's design with the latch mask head, trained on corpus 2.2
    (RESULTS.md, "Learned mask heads, session 8"); ``polco-minilm-ft`` is the fine-tuned slot parser
    (grid and robot, `env` picks the heads).
    `precision` is the slot parser's arithmetic: "fp32" parses as the trained model does, "bf16"
    about 3x faster on CPUs with AMX or AVX-512-BF16, agreeing on 99.8-99.9% of test texts
    (benchmarks/results/parser_throughput.json). Either runs on one torch thread per call;
    ``workers=2`` runs its batches on two threads side by side (same specs, for large batches of texts).
    """
    path = Path(name)
    if not (path.suffix == ".pt" and path.exists()):
        names = available_interpreters()
        if name not in names:
            raise ValueError(f"unknown interpreter {name!r}; valid: {', '.join(names) or '(none shipped)'}")
        path = CHECKPOINTS / f"{name}.pt"
    if is_parser_checkpoint(path):
        return load_parser(path, env, precision, workers)
    if precision != "fp32" or workers != 1:
        raise ValueError(f"interpreter {name!r} runs in fp32 on one worker only; precision {precision!r} and "
                         f"workers {workers} are for polco-minilm-ft")
    if env != "grid":
        raise ValueError(f"interpreter {name!r} reads grid texts only; for env {env!r} use polco-minilm-ft")
    return load_interpreter_file(path)


__all__ = ["Interpreter", "SlotParser", "available_interpreters", "load_interpreter", "save_interpreter"]
