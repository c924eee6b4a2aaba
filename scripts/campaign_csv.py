"""Reading the runner's campaign.csv: a column by its stage and name, its unit from the header
("forcing.summary.p_y.max_abs_delta_slope [deg]"). The runner gives angles in degrees; a table
written before it did gives them in rad, and `degrees` reads both."""
import math


def value(row, stage, key):
    """(value, unit) of the column `stage.key [unit]` of one campaign.csv row."""
    prefix = f"{stage}.{key} ["
    for name, text in row.items():
        if name.startswith(prefix):
            return float(text), name[len(prefix):-1]
    raise KeyError(f"campaign.csv has no column {stage}.{key} (its columns: {', '.join(row)})")


def degrees(row, stage, key):
    number, unit = value(row, stage, key)
    if unit == "deg":
        return number
    if unit == "rad":
        return number * 180.0 / math.pi
    raise ValueError(f"campaign.csv column {stage}.{key} is in {unit}, not an angle")
