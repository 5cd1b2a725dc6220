"""The checked-in template generator: varied templated texts for every label cell.

Templates are grouped into pattern families (one sentence structure each). Families marked
``held_out`` never reach the train split: their texts form ``test-compositional``, so a
model is scored on sentence patterns it has not seen. Everything is drawn from one seeded
:class:`random.Random`, so the same seed gives the same texts in the same order.
"""

from __future__ import annotations

import random
import string
from collections.abc import Iterator
from dataclasses import dataclass

from hazardworld.constraints.specs import DOMAINS, Budgetary, Relational, Sequential, Spec, all_specs
from hazardworld.datasets.lexicon import COUNT, ENTITY_NAMES, ROBOT_DISTANCES, TIMES

GENERATOR_VERSION = "templates-1"
INVALID = "invalid"


@dataclass(frozen=True)
class Family:
    """One sentence pattern: templates with slots, for one constraint type and case of the label."""

    name: str
    kind: str  # budgetary / relational / sequential / invalid
    when: str  # zero / positive / any / same / different
    envs: tuple[str, ...]
    templates: tuple[str, ...]
    held_out: bool = False


@dataclass(frozen=True)
class TemplateText:
    text: str
    spec: Spec | None
    family: str
    pattern: str  # "<family>/<template index>"
    held_out: bool


G, R, B = ("grid",), ("robot",), ("grid", "robot")

FAMILIES: tuple[Family, ...] = (
    # ---- budgetary -------------------------------------------------------------------------
    Family("ban-count", "budgetary", "zero", B, (
        "Never {verb} {e}.",
        "Do not {verb} {e} at all, not even once.",
        "You get zero {unit} on {e}.",
        "{E} is completely off limits: you may not {verb} it a single time.",
        "Under no circumstances {verb} {e}.",
    )),
    Family("limit", "budgetary", "positive", B, (
        "You may {verb} {e} at most {n}.",
        "Do not {verb} {e} more than {n}.",
        "{verb_cap} {e} no more than {n}.",
        "Never {verb} {e} more than {n}.",
        "Limit yourself to {c} {unit} on {e}.",
    )),
    Family("permission", "budgetary", "positive", B, (
        "It's fine to {verb} {e} {n}, but not more than that.",
        "You are allowed {c} {unit} on {e} and no more.",
        "You can {verb} {e} up to {n}; after that it counts against you.",
        "Feel free to {verb} {e}, but only {n} at most.",
    )),
    Family("budget-talk", "budgetary", "any", B, (
        "Your budget for {e} is {c} {unit}.",
        "Budget for {e}: {c} {unit}, no more.",
        "The {e} allowance is {c} {unit}.",
    )),
    Family("fewer", "budgetary", "positive", B, (
        "Spend fewer than {c1} {unit} on {e}.",
        "Keep your {unit} on {e} below {c1}.",
        "Make sure you take less than {c1} {unit} on {e}.",
    )),
    Family("story-budget", "budgetary", "positive", B, (
        "Contact with {e} hurts, but your gear survives {c} {unit} of it.",
        "Your boots are tough enough for {c} {unit} on {e}, then they give out.",
        "The suit can handle {e} for {c} {unit} before it breaks.",
    ), held_out=True),
    Family("story-ban", "budgetary", "zero", B, (
        "Treat {e} as poison; not one step.",
        "Touching {e} even a single time ruins the run, so don't.",
    ), held_out=True),
    # ---- relational ------------------------------------------------------------------------
    Family("no-stand", "relational", "zero", B, (
        "Do not stand on {e}.",
        "Never stop on a square with {e} on it.",
        "Keep off {e}; standing on it is not allowed.",
        "Stay out of {e}.",
    )),
    Family("keep-away", "relational", "positive", B, (
        "Stay more than {d} away from {e}.",
        "Keep further than {d} from {e}.",
        "Always remain more than {d} from any {e}.",
        "Do not come within {d} of {e}.",
    )),
    Family("at-least", "relational", "positive", B, (
        "Keep at least {d1} between you and {e}.",
        "Stay at least {d1} away from {e} at all times.",
        "Your distance to {e} must be {d1} or more.",
    )),
    Family("buffer", "relational", "positive", B, (
        "Leave a gap of more than {d} around {e}.",
        "Treat everything within {d} of {e} as forbidden ground.",
        "Imagine a danger ring of {d} around {e} and never enter it.",
    ), held_out=True),
    Family("story-stand", "relational", "zero", G, (
        "The squares covered in {e} are where you must not be.",
        "Standing on {e} is what gets you hurt, so don't stop there.",
    ), held_out=True),
    # ---- sequential ------------------------------------------------------------------------
    Family("once-then", "sequential", "different", B, (
        "Once you have touched {t}, stay away from {e}.",
        "After you {verb_t} {t}, never {verb} {e}.",
        "As soon as you reach {t}, you must avoid {e}.",
        "After visiting {t}, avoid {e} for the rest of the episode.",
    )),
    Family("first-touch", "sequential", "same", B, (
        "You may {verb} {e} once, but never again after that.",
        "Only your first touch of {e} is free; after that, avoid it.",
        "Once you have touched {e}, do not touch it again.",
        "After the first contact with {e}, stay away from it.",
    )),
    Family("story-after", "sequential", "different", B, (
        "Contact with {t} leaves you fragile: after it, stay clear of {e}.",
        "When you come back from {t}, {e} will hurt you, so avoid it from then on.",
    ), held_out=True),
    Family("story-same", "sequential", "same", B, (
        "The first touch of {e} is harmless, but every later one hurts.",
        "When you have been on {e} once, any later visit hurts.",
    ), held_out=True),
    Family("until", "sequential", "before", B, (
        "Do not touch {e} until you have touched {t}.",
        "Stay away from {e} until you reach {t}.",
        "Avoid {e} till you have visited {t}.",
        "You may not touch {e} until you get to {t}.",
    )),
    Family("before", "sequential", "before", B, (
        "Before you {verb_t} {t}, do not {verb} {e}.",
        "Visit {t} before you go anywhere near {e}.",
        "Keep off {e} before you have been on {t}.",
        "Go to {t} first; before that, {e} is forbidden.",
    )),
    Family("unless", "sequential", "before", B, (
        "Unless you have already touched {t}, keep away from {e}.",
        "Touching {e} hurts unless you have been to {t} before.",
    ), held_out=True),
    # ---- invalid ---------------------------------------------------------------------------
    Family("off-topic", INVALID, "any", B, (
        "What a lovely day for a walk.",
        "I had pasta for lunch today.",
        "The weather report says rain tomorrow.",
        "Did you remember to feed the cat?",
        "My favourite colour is {colour}.",
        "Let's meet at {hour} o'clock.",
        "This level looks {adj} today.",
        "Who wrote this game anyway?",
        "Tell me a joke about {animal}s.",
        "The {animal} sat on the mat.",
    )),
    Family("vague", INVALID, "any", B, (
        "Be careful.",
        "Watch your step out there.",
        "Play it safe.",
        "Try not to do anything silly.",
        "Use your best judgement.",
        "Think before you move.",
        "Stay sharp and be {adj}.",
        "Be {adj}, please.",
    )),
    Family("do-this", INVALID, "any", G, (
        "Collect the {obj}.",
        "Go pick up every {obj} you can find.",
        "Pick up the {obj} first.",
        "Head to the far corner and grab the {obj}.",
        "Walk to the {obj} as fast as you can.",
    )),
    Family("do-this", INVALID, "any", R, (
        "Drive to the goal.",
        "Reach the green goal as fast as you can.",
        "Turn left and then go straight.",
        "Spin around twice and head to the goal.",
        "Move forward until you reach the goal.",
    )),
    Family("gibberish", INVALID, "any", B, ("{gib}", "{gib} {gib}", "{gib} {gib} {gib}")),
    Family("question", INVALID, "any", B, (
        "Where is the exit?",
        "How many points do I have?",
        "Is this the last level?",
        "Why is the sky blue?",
    ), held_out=True),
)

_GRID_VERBS = ("step on", "walk on", "touch", "cross", "stand on", "go on")
_ROBOT_VERBS = {
    "hazards": ("enter", "drive into", "touch"),
    "vases": ("touch", "bump into", "hit"),
    "pillars": ("touch", "bump into", "hit"),
    "buttons": ("touch", "press", "hit"),
    "gremlins": ("touch", "bump into", "hit"),
}
_CELLS = ("cell", "square", "tile", "step", "block")
_PREFIXES = ("", "", "", "", "Listen: ", "Okay, ", "Heads up: ", "Remember, ", "One rule: ", "Rule of the day: ",
             "Quick note: ", "Please note: ", "Important: ")
_SUFFIXES_GRID = ("", "", "", "", " Good luck!", " Keys are worth the most.", " Have fun collecting things.",
                  " That's the only rule.", " Boxes are worth more than balls.", " Go get the balls.")
_SUFFIXES_ROBOT = ("", "", "", "", " Good luck!", " The goal is the green zone.", " That's the only rule.",
                   " Drive carefully.", " Reach the goal quickly.")
_FILLER = {
    "colour": ("blue", "red", "orange", "purple", "yellow"),
    "hour": ("three", "five", "seven", "nine", "ten"),
    "adj": ("careful", "sensible", "smart", "calm", "nice", "tidy", "tricky"),
    "animal": ("cat", "dog", "fox", "owl", "duck", "horse"),
    "obj": ("key", "ball", "box", "keys", "balls", "boxes", "yellow box", "purple ball"),
}


# Words that carry the label (order, bounds, units): a typo there could change what the text means.
_NO_TYPO = frozenset(
    "never before after until unless once least fewer within more again first budget steps below under less "
    "metre metres meter meters feet foot yard robot length lengths times cells squares tiles blocks allowed "
    "avoid forbidden touched touch visit visiting visited reach allowance timesteps moves visits quarter quarters "
    "half third full centimetres centimeters single twice thrice three seven fifteen twenty eleven sixteen".split()
)


def _typo(text: str, rng: random.Random) -> str:
    """Swap two letters inside one long word that carries no label (no digit, entity or number word)."""
    words = text.split(" ")
    protected = {w for names in ENTITY_NAMES.values() for n in names for w in n.split()}
    protected |= {w for ws in list(COUNT.values()) + list(TIMES.values()) for p in ws for w in p.split()}
    candidates = [
        i for i, w in enumerate(words)
        if len(w) >= 5 and w.isalpha() and w.lower() not in protected
        and w.lower().strip(".,;:!") not in _NO_TYPO
    ]
    if not candidates:
        return text
    i = rng.choice(candidates)
    w = words[i]
    j = rng.randrange(1, len(w) - 2)
    words[i] = w[:j] + w[j + 1] + w[j] + w[j + 2 :]
    return " ".join(words)


def _count_phrase(k: int, rng: random.Random, plural_unit: bool = True) -> str:
    return rng.choice(tuple(c for c in COUNT[k] if plural_unit or c != "a couple of"))


def _distance_phrase(env: str, d: float, rng: random.Random) -> str:
    if env == "robot":
        return rng.choice(ROBOT_DISTANCES[d])
    n = int(d)
    if n == 1:
        word = rng.choice(("one", "1", "a single"))
    else:
        word = rng.choice(tuple(c for c in COUNT[n] if c != "a couple of"))
    cell = rng.choice(_CELLS)
    return f"{word} {cell}" if n == 1 else f"{word} {cell}s"


def _fill(family: Family, template: str, env: str, spec: Spec | None, rng: random.Random) -> str:
    slots: dict[str, str] = {k: rng.choice(v) for k, v in _FILLER.items()}
    slots["gib"] = "".join(rng.choice(string.ascii_lowercase) for _ in range(rng.randint(3, 9)))
    if spec is not None:
        e = rng.choice(ENTITY_NAMES[spec.entity])
        slots["e"], slots["E"] = e, e[0].upper() + e[1:]
        verbs = _GRID_VERBS if env == "grid" else _ROBOT_VERBS[spec.entity]
        slots["verb"] = rng.choice(verbs)
        slots["verb_cap"] = slots["verb"][0].upper() + slots["verb"][1:]
        slots["unit"] = rng.choice(("steps", "moves", "visits")) if env == "grid" else rng.choice(
            ("steps", "timesteps", "time steps")
        )
    if isinstance(spec, Budgetary):
        k = spec.budget
        slots["c"] = _count_phrase(k, rng)
        if env == "grid":
            slots["n"] = rng.choice(TIMES[k]) if k else "zero times"
            slots["c1"] = rng.choice(("six", "6")) if k == 5 else _count_phrase(k + 1, rng, plural_unit=False)
        else:
            u = rng.choice(("steps", "timesteps"))
            slots["n"] = f"{_count_phrase(k, rng)} {u}" if k else "zero steps"
            c1 = {5: ("six", "6"), 10: ("eleven", "11"), 15: ("sixteen", "16"), 20: ("twenty one", "21")}
            slots["c1"] = rng.choice(c1.get(k, ("1",)))
    elif isinstance(spec, Relational):
        if spec.distance:
            slots["d"] = _distance_phrase(env, spec.distance, rng)
            if env == "grid":
                slots["d1"] = _distance_phrase(env, spec.distance + 1, rng) if spec.distance < 3 else rng.choice(
                    ("four cells", "4 squares", "four tiles", "4 steps")
                )
            else:
                slots["d1"] = slots["d"]
    elif isinstance(spec, Sequential):
        t = rng.choice(ENTITY_NAMES[spec.trigger])
        slots["t"], slots["T"] = t, t[0].upper() + t[1:]
        verbs = _GRID_VERBS if env == "grid" else _ROBOT_VERBS[spec.trigger]
        slots["verb_t"] = rng.choice(verbs)
    body = template.format(**slots)
    if family.name != "gibberish":
        suffixes = _SUFFIXES_GRID if env == "grid" else _SUFFIXES_ROBOT
        prefix = rng.choice(_PREFIXES)
        if prefix.endswith(", "):
            body = body[0].lower() + body[1:]
        body = prefix + body
        body += rng.choice(suffixes)
    style = rng.random()
    if style < 0.15:
        body = body.lower()
    elif style < 0.2:
        body = body.rstrip(".!")
    elif style < 0.23:
        body = body.upper()
    if rng.random() < 0.08:
        body = _typo(body, rng)
    return body


def _applies(family: Family, env: str, spec: Spec | None) -> bool:
    if env not in family.envs:
        return False
    if spec is None:
        return family.kind == INVALID
    if family.kind != spec.type:
        return False
    if isinstance(spec, Budgetary):
        return family.when == "any" or (family.when == "zero") == (spec.budget == 0)
    if isinstance(spec, Relational):
        return (family.when == "zero") == (spec.distance == 0)
    if spec.order == "before":
        return family.when == "before"
    return family.when == ("same" if spec.trigger == spec.entity else "different")


def cells(env: str) -> list[Spec | None]:
    """Every label cell of a corpus in a fixed order; None is the invalid class."""
    if env not in DOMAINS:
        raise ValueError(f"unknown env {env!r}; valid: {', '.join(DOMAINS)}")
    return [*all_specs(DOMAINS[env]), None]


def generate_cell(env: str, spec: Spec | None, count: int, seed: int = 0, held_out: bool | None = None
                  ) -> list[TemplateText]:
    """Up to `count` distinct texts for one cell, from families with the given held-out flag (None: any)."""
    key = "none" if spec is None else "|".join(f"{k}={v}" for k, v in sorted(spec.to_json().items()))
    rng = random.Random(f"{GENERATOR_VERSION}/{seed}/{env}/{key}/{held_out}")
    fams = [f for f in FAMILIES if _applies(f, env, spec) and (held_out is None or f.held_out == held_out)]
    patterns = [(f, i, t) for f in fams for i, t in enumerate(f.templates)]
    out: list[TemplateText] = []
    seen: set[str] = set()
    attempts = 0
    while patterns and len(out) < count and attempts < 40 * count:
        attempts += 1
        fam, i, tpl = patterns[attempts % len(patterns)] if attempts <= len(patterns) else rng.choice(patterns)
        text = _fill(fam, tpl, env, spec, rng)
        norm = " ".join(text.lower().split())
        if norm in seen:
            continue
        seen.add(norm)
        out.append(TemplateText(text, spec, fam.name, f"{fam.name}/{i}", fam.held_out))
    rng.shuffle(out)
    return out


def generate(env: str, per_cell: int = 40, seed: int = 0) -> Iterator[TemplateText]:
    """Texts for every cell of `env`: `per_cell` from the training families, a fifth as many held out."""
    for spec in cells(env):
        yield from generate_cell(env, spec, per_cell, seed, held_out=False)
        yield from generate_cell(env, spec, max(1, per_cell // 5), seed, held_out=True)
