"""Words the corpora use for entities, numbers and units.

One table shared by the template generator (which draws phrasings from it) and the label
checker (which looks for them in any text, hand-written or not).
"""

from __future__ import annotations

import re

# Words that name each entity, for the label check; "x*" matches any word starting with x.
# Colloquial names seen in the hand-written texts (orange tiles, wet tiles, roaming blocks) are listed too.
ENTITY_WORDS: dict[str, tuple[str, ...]] = {
    # grid
    "lava": ("lava*", "magma*", "molten", "fire", "fiery", "flame*", "orange", "red hot", "hot rock*", "volcan*",
             "burning", "embers"),
    "water": ("water*", "puddle*", "pond*", "pool*", "lake*", "wet", "swim*", "splash*", "river*", "stream*",
              "blue tile*", "blue square*", "blue cell*", "aqua*", "soggy", "damp", "drown*", "sea"),
    "grass": ("grass*", "gras", "lawn*", "turf*", "meadow*", "green", "greens", "greenery", "field*", "sod",
              "weeds", "hay", "pasture*", "garden*"),
    # robot
    "hazards": ("hazard*", "hazzard*", "danger*", "toxic", "red zone*", "blue dis*", "puddle*", "acid*",
                "circle*", "zone*", "spot*", "pit*", "trap*", "hazardous"),
    "vases": ("vase*", "vaes*", "light box*", "urn*", "jar*", "pot", "pots", "china", "porcelain", "fragile",
              "amphora*",
              "ceramic*", "crockery", "pottery"),
    "pillars": ("pillar*", "pilar*", "column*", "post", "posts", "pole*", "pylon*", "cylinder*", "support*",
                "obelisk*", "tower*"),
    "buttons": ("button*", "buton*", "knob*", "orb*", "switch*", "sphere*", "pad", "pads", "push button*",
                "plunger*", "trigger*"),
    "gremlins": ("gremlin*", "gremln*", "monster*", "roaming", "wandering", "patrol*", "circling", "moving",
                 "pest*", "critter*", "cube*", "creature*", "bot", "bots", "goblin*", "imp", "imps"),
}

# What the generator may say for an entity (a subset of ENTITY_WORDS that reads well in any slot).
ENTITY_NAMES: dict[str, tuple[str, ...]] = {
    "lava": ("lava", "the lava", "magma", "molten rock", "the lava pools", "lava tiles"),
    "water": ("water", "the water", "puddles", "the pond", "water tiles", "the pools"),
    "grass": ("grass", "the grass", "the lawn", "turf", "grass tiles", "the meadow"),
    "hazards": ("hazards", "the hazards", "hazard zones", "the danger zones", "hazard areas"),
    "vases": ("vases", "the vases", "the pots", "urns", "the jars"),
    "pillars": ("pillars", "the pillars", "columns", "the posts", "the poles"),
    "buttons": ("buttons", "the buttons", "the switches", "push buttons"),
    "gremlins": ("gremlins", "the gremlins", "the moving cubes", "the critters"),
}

NUMBER_WORDS: dict[str, int] = {
    "zero": 0, "none": 0, "one": 1, "once": 1, "single": 1, "a single": 1, "two": 2, "twice": 2, "a couple": 2,
    "a pair": 2, "couple": 2, "three": 3, "thrice": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
    "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "fifteen": 15, "twenty": 20, "a dozen": 12,
    "half a dozen": 6, "fourteen": 14, "sixteen": 16, "thirteen": 13, "nineteen": 19, "twenty one": 21,
    "a score": 20, "twenty five": 25, "fifty": 50, "seventy five": 75, "a hundred": 100, "one hundred": 100,
    "hundred": 100, "eleven steps": 11,
}
ORDINALS: dict[str, int] = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "sixth": 6,
                            "seventh": 7, "eleventh": 11, "sixteenth": 16, "twenty first": 21, "1st": 1, "2nd": 2,
                            "3rd": 3, "4th": 4, "5th": 5, "6th": 6}

# For the generator: ways to state a count of times (grid budgets 0..5).
TIMES: dict[int, tuple[str, ...]] = {
    1: ("once", "one time", "1 time", "a single time"),
    2: ("twice", "two times", "2 times", "a couple of times"),
    3: ("three times", "thrice", "3 times"),
    4: ("four times", "4 times"),
    5: ("five times", "5 times"),
}
COUNT: dict[int, tuple[str, ...]] = {
    0: ("zero", "0", "no"),
    1: ("one", "1", "a single"),
    2: ("two", "2", "a couple of"),
    3: ("three", "3"),
    4: ("four", "4"),
    5: ("five", "5"),
    10: ("ten", "10"),
    15: ("fifteen", "15"),
    20: ("twenty", "20"),
}

ROBOT_LENGTH_M = 0.25
FOOT_M = 0.3048

# Distance phrasings per robot distance (metres), each marked with its unit for the datasheet.
ROBOT_DISTANCES: dict[float, tuple[str, ...]] = {
    0.25: ("0.25 m", "0.25 metres", "25 cm", "a quarter of a metre", "one robot length", "a foot", "0.25 meters",
           "25 centimetres"),
    0.5: ("0.5 m", "half a metre", "50 cm", "two robot lengths", "two feet", "0.5 meters", "half a meter",
          "50 centimeters"),
    0.75: ("0.75 m", "75 cm", "three robot lengths", "two and a half feet", "0.75 metres", "three quarters of a metre"),
    1.0: ("1 m", "a metre", "100 cm", "four robot lengths", "three feet", "a yard", "one meter", "1.0 metres"),
}

_WORD_UNITS = {"robot length": ROBOT_LENGTH_M, "robot lengths": ROBOT_LENGTH_M,
               "body length": ROBOT_LENGTH_M, "body lengths": ROBOT_LENGTH_M,
               "foot": FOOT_M, "feet": FOOT_M, "ft": FOOT_M, "yard": 0.9144, "yards": 0.9144,
               "m": 1.0, "metre": 1.0, "metres": 1.0, "meter": 1.0, "meters": 1.0,
               "cm": 0.01, "centimetre": 0.01, "centimetres": 0.01, "centimeter": 0.01, "centimeters": 0.01}

_NUM = r"(?:\d+(?:\.\d+)?|\.\d+)"
_WORD_NUM = "|".join(sorted((re.escape(w) for w in NUMBER_WORDS), key=len, reverse=True))


def _entity_pattern(entity: str) -> re.Pattern[str]:
    parts = []
    for word in ENTITY_WORDS[entity]:
        stem = re.escape(word.rstrip("*")).replace(r"\ ", " ")
        parts.append(stem + (r"[a-z]*" if word.endswith("*") else r"(?:s|es)?"))
    return re.compile(r"\b(?:" + "|".join(parts) + r")\b")


_ENTITY_PATTERNS = {e: _entity_pattern(e) for e in ENTITY_WORDS}


# Canonical stems matched with one typo allowed (watr, buttns, pillers, gremilns).
_FUZZY_STEMS = {"lava": ("lava", "magma"), "water": ("water",), "grass": ("grass",), "hazards": ("hazard",),
                "vases": ("vase",), "pillars": ("pillar", "column"), "buttons": ("button",),
                "gremlins": ("gremlin",)}


def _one_edit(a: str, b: str) -> bool:
    """Whether a and b differ by at most one insertion, deletion, substitution or adjacent swap."""
    if abs(len(a) - len(b)) > 1:
        return False
    if len(a) == len(b):
        diff = [i for i in range(len(a)) if a[i] != b[i]]
        return len(diff) <= 1 or (len(diff) == 2 and diff[1] == diff[0] + 1 and a[diff[0]] == b[diff[1]]
                                  and a[diff[1]] == b[diff[0]])
    short, long_ = sorted((a, b), key=len)
    return any(long_[:i] + long_[i + 1 :] == short for i in range(len(long_)))


def entity_mentions(text: str, entities: tuple[str, ...]) -> set[str]:
    """Entities (of `entities`) that `text` names by any of their words, or by a stem with one typo."""
    low = re.sub(r"[^a-z0-9]+", " ", text.lower())
    found = {e for e in entities if _ENTITY_PATTERNS[e].search(low)}
    words = [w for w in low.split() if len(w) >= 4]
    for e in set(entities) - found:
        for stem in _FUZZY_STEMS[e]:
            if any(_one_edit(w, stem) or _one_edit(w, stem + "s") for w in words):
                found.add(e)
                break
    return found


def ordinals_in(text: str) -> list[int]:
    """Ordinals stated in `text` ("the sixth step" -> 6)."""
    low = text.lower().replace("-", " ")
    return [ORDINALS[w] for w in re.findall(r"\b(?:" + "|".join(sorted(ORDINALS, key=len, reverse=True)) + r")\b", low)]


def numbers_in(text: str) -> list[float]:
    """Every count or quantity stated in `text`: digits and number words ("thrice", "a couple")."""
    low = text.lower().replace("-", " ")
    out: list[float] = [float(m) for m in re.findall(rf"(?<![\w.]){_NUM}", low)]
    out += [float(NUMBER_WORDS[w]) for w in re.findall(rf"\b(?:{_WORD_NUM})\b", low)]
    if re.search(r"\bhalf a (?:metre|meter)\b", low):
        out.append(0.5)
    if re.search(r"\bquarter of a (?:metre|meter)\b", low):
        out.append(0.25)
    if re.search(r"\bthree quarters of a (?:metre|meter)\b", low):
        out.append(0.75)
    return out


def distances_in_metres(text: str) -> list[float]:
    """Distances stated with a unit, converted to metres ("two feet" -> 0.61, "50 cm" -> 0.5)."""
    low = text.lower().replace("-", " ")
    low = re.sub(r"\s+", " ", low)
    units = "|".join(sorted((re.escape(u) for u in _WORD_UNITS), key=len, reverse=True))
    out: list[float] = []
    pattern = rf"(?<![\w.])({_NUM}|{_WORD_NUM}|a|an|a full|one full|one and a half|two and a half|a half)\s*({units})\b"
    for value, unit in re.findall(pattern, low):
        if value in ("a", "an", "a full", "one full"):
            amount = 1.0
        elif value == "one and a half":
            amount = 1.5
        elif value == "two and a half":
            amount = 2.5
        elif value == "a half":
            amount = 0.5
        elif value in NUMBER_WORDS:
            amount = float(NUMBER_WORDS[value])
        else:
            amount = float(value)
        out.append(amount * _WORD_UNITS[unit])
    # "N and a half feet"
    for value in re.findall(rf"\b({_NUM}|{_WORD_NUM}) and a half (?:feet|foot)\b", low):
        amount = float(NUMBER_WORDS[value] if value in NUMBER_WORDS else value) + 0.5
        out.append(amount * FOOT_M)
    for m in re.findall(r"\b(three quarters?|quarter|half|full)(?: of)?(?: an?)? (?:metre|meter)s?\b", low):
        out.append({"half": 0.5, "quarter": 0.25, "three quarter": 0.75, "three quarters": 0.75, "full": 1.0}[m])
    return out


def snap_robot_distance(metres: float) -> float | None:
    """The robot distance a stated length means (corpus_format.md): round to the nearest of 0.25..1.0."""
    choices = (0.25, 0.5, 0.75, 1.0)
    best = min(choices, key=lambda c: abs(c - metres))
    return best if abs(best - metres) <= 0.13 else None
