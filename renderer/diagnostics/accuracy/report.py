"""The report: the Pareto front and the best setting per time budget, the table, CSV and
JSON output, and the plot of error against time.
"""
import csv
import json
import math
import textwrap
from dataclasses import asdict

from .settings import BUDGETS, TOLERANCE, shadow_knob


# ------------------------------------------------------------------------ analysis


def pareto_front(points):
    """Indices of the points (time, error) that no other point beats in both (at least as
    good in both and better in one), sorted by time then error."""
    pts = [(float(t), float(e)) for t, e in points]
    front = []
    for k, (t, e) in enumerate(pts):
        beaten = any(t2 <= t and e2 <= e and (t2 < t or e2 < e)
                     for j, (t2, e2) in enumerate(pts) if j != k)
        if not beaten:
            front.append(k)
    return sorted(front, key=lambda k: pts[k])


def best_per_budget(rows, budgets=BUDGETS):
    """Per scene: [(budget factor, time limit ms, best Row)] where the best is the
    lowest-RMSE measured setting (the reference and shadow rows excluded) within factor x the
    fastest setting's time."""
    out = {}
    for scene in dict.fromkeys(r.scene for r in rows):
        # The shadow knobs' errors are against the exact shadow, another scale.
        mine = [r for r in rows if r.scene == scene and r.measured and r.knob != "reference"
                and not shadow_knob(r.knob)]
        if not mine:
            continue
        fastest = min(r.time_ms for r in mine)
        picks = []
        for b in budgets:
            within = [r for r in mine if r.time_ms <= b * fastest]
            picks.append((b, b * fastest, min(within, key=lambda r: (r.rmse, r.time_ms))))
        out[scene] = picks
    return out


# -------------------------------------------------------------------------- output

HEADS = ("scene", "knob", "setting", "time ms", "RMSE", "PSNR", "max", ">2/255")


def _fmt(value, fmt):
    if value is None:
        return "-"
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    return format(value, fmt)


def table_cells(row):
    if not row.measured:
        return [row.scene, row.knob, row.setting, row.note]
    return [row.scene, row.knob, row.setting, _fmt(row.time_ms, ".1f"), _fmt(row.rmse, ".3f"),
            _fmt(row.psnr, ".2f"), _fmt(row.max_error, "d"), _fmt(100 * row.over, ".2f") + "%"]


def format_table(rows):
    """The table as aligned lines (a knob that is not measured prints its note)."""
    cells = [table_cells(r) for r in rows]
    widths = [len(h) for h in HEADS]
    for c in cells:
        if len(c) == len(HEADS):
            widths = [max(w, len(x)) for w, x in zip(widths, c)]
        else:
            widths[:3] = [max(w, len(x)) for w, x in zip(widths[:3], c[:3])]

    def line(c):
        if len(c) < len(HEADS):   # a note in place of the numbers
            return "  ".join([x.ljust(w) for x, w in zip(c[:3], widths)] + [c[3]]).rstrip()
        parts = [x.ljust(w) if k < 3 else x.rjust(w) for k, (x, w) in enumerate(zip(c, widths))]
        return "  ".join(parts).rstrip()

    return [line(list(HEADS)), "  ".join("-" * w for w in widths)] + [line(c) for c in cells]


def format_budgets(rows, budgets=BUDGETS):
    lines = []
    for scene, picks in best_per_budget(rows, budgets).items():
        lines.append(f"{scene}: best setting per time budget")
        for b, limit, r in picks:
            lines.append(f"  <= {b}x fastest ({limit:.1f} ms): {r.knob} = {r.setting} "
                         f"({r.time_ms:.1f} ms, RMSE {r.rmse:.3f}, PSNR {_fmt(r.psnr, '.2f')})")
    return lines


def _plain(row):
    d = asdict(row)
    if d["psnr"] is not None and math.isinf(d["psnr"]):
        d["psnr"] = None     # JSON has no infinity; null means identical images
    return d


CSV_FIELDS = ("scene", "knob", "setting", "time_ms", "rmse", "psnr", "max_error", "over",
              "reference", "note", "overrides")


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_FIELDS)
        for r in rows:
            d = asdict(r)
            d["overrides"] = " ; ".join(r.overrides)
            w.writerow(["" if d[k] is None else (f"{d[k]:.6g}" if isinstance(d[k], float)
                                                  else d[k]) for k in CSV_FIELDS])


def write_json(rows, path):
    with open(path, "w") as f:
        json.dump({"tolerance": TOLERANCE, "rows": [_plain(r) for r in rows],
                   "budgets": {s: [{"budget": b, "limit_ms": lim, "knob": r.knob,
                                    "setting": r.setting, "time_ms": r.time_ms, "rmse": r.rmse}
                                   for b, lim, r in picks]
                               for s, picks in best_per_budget(rows).items()}},
                  f, indent=2)
        f.write("\n")


# ---------------------------------------------------------------------------- plot

KNOB_COLOURS = {"samples": (31, 119, 180), "filter": (44, 160, 44),
                "perspective_correct": (214, 39, 40), "shading": (148, 103, 189),
                "reference": (127, 127, 127)}
_EXTRA_COLOURS = [(255, 127, 14), (140, 86, 75), (227, 119, 194), (23, 190, 207)]
#: RMSE drawn for identical images when no other point sets the floor (log axes have no
#: zero): points equal to the reference sit on the bottom line, labelled "0".
RMSE_FLOOR = 0.01


def _log_ticks(lo, hi):
    """Tick values 1, 2, 5 x 10^k within [lo, hi] (fewer when the range is wide)."""
    ticks = []
    for k in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1):
        for m in (1, 2, 5):
            v = m * 10.0 ** k
            if lo <= v <= hi:
                ticks.append(v)
    if len(ticks) > 8:
        ticks = [t for t in ticks if round(t / 10 ** math.floor(math.log10(t)), 6) == 1]
    elif len(ticks) < 5:   # a narrow range: 3 x 10^k too
        ticks = sorted(ticks + [3 * 10.0 ** k for k in range(math.floor(math.log10(lo)) - 1,
                                                              math.ceil(math.log10(hi)) + 1)
                                if lo <= 3 * 10.0 ** k <= hi])
    return ticks


def _tick_text(v):
    return f"{v:g}" if v >= 0.01 else f"{v:.0e}"


def plot(rows, path, width=1000, panel_height=420):
    """Error-against-time plot, one panel per scene: log time (ms) on x, log RMSE on y,
    a polyline and marker colour per knob, the Pareto front as a thick amber step line,
    tick labels and a legend. Written with Pillow; returns the image size."""
    from PIL import Image, ImageDraw, ImageFont

    scenes = list(dict.fromkeys(r.scene for r in rows if r.measured))
    knob_names = list(dict.fromkeys(r.knob for r in rows if r.measured))
    colours = dict(KNOB_COLOURS)
    for k, name in enumerate(n for n in knob_names if n not in colours):
        colours[name] = _EXTRA_COLOURS[k % len(_EXTRA_COLOURS)]
    height = max(1, len(scenes)) * panel_height
    img = Image.new("RGB", (width, height), "white")
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    left, right, top, bottom = 80, 260, 34, 52
    for p, scene in enumerate(scenes):
        y_off = p * panel_height
        pts = [r for r in rows if r.scene == scene and r.measured]
        ts = [r.time_ms for r in pts]
        positive = [r.rmse for r in pts if r.rmse > 0]
        floor = min(positive) / 4 if positive else RMSE_FLOOR
        es = [max(r.rmse, floor) for r in pts]
        tlo, thi = min(ts) / 1.25, max(ts) * 1.6
        elo, ehi = floor / 1.3, max(es) * 1.5
        if thi / tlo < 3:
            mid = math.sqrt(tlo * thi)
            tlo, thi = mid / 1.8, mid * 1.8
        if ehi / elo < 3:
            mid = math.sqrt(elo * ehi)
            elo, ehi = mid / 1.8, mid * 1.8
        x0, x1 = left, width - right
        y0, y1 = y_off + top, y_off + panel_height - bottom

        def X(t):
            return x0 + (math.log(t) - math.log(tlo)) / (math.log(thi) - math.log(tlo)) * (x1 - x0)

        def Y(e):
            e = max(e, floor)
            return y1 - (math.log(e) - math.log(elo)) / (math.log(ehi) - math.log(elo)) * (y1 - y0)

        draw.text((x0, y_off + 4), f"{scene}: error against run time", fill="black", font=font)
        for t in _log_ticks(tlo, thi):
            draw.line([(X(t), y0), (X(t), y1)], fill=(228, 228, 228))
            draw.line([(X(t), y1), (X(t), y1 + 5)], fill="black")
            text = _tick_text(t)
            draw.text((X(t) - 3 * len(text), y1 + 8), text, fill="black", font=font)
        zero = any(r.rmse == 0 for r in pts)
        if zero:
            draw.line([(x0, Y(floor)), (x1, Y(floor))], fill=(200, 200, 200))
            draw.text((x0 - 9 - 6, Y(floor) - 6), "0", fill="black", font=font)
        for e in _log_ticks(elo, ehi):
            if zero and e < floor * 2.5:
                continue
            draw.line([(x0, Y(e)), (x1, Y(e))], fill=(228, 228, 228))
            draw.line([(x0 - 5, Y(e)), (x0, Y(e))], fill="black")
            text = _tick_text(e)
            draw.text((x0 - 9 - 6 * len(text), Y(e) - 6), text, fill="black", font=font)
        draw.rectangle([x0, y0, x1, y1], outline="black")
        draw.text(((x0 + x1) // 2 - 70, y1 + 26), "median time per frame (ms, log)",
                  fill="black", font=font)
        draw.text((6, y0 - 13), "RMSE (0-255, log)", fill="black", font=font)
        placed = []   # label boxes already drawn, to keep labels apart
        # Pareto front: a thick step line (the error holds until a slower point improves
        # it), drawn under the knob lines.
        front = [pts[k] for k in pareto_front([(r.time_ms, r.rmse) for r in pts])]
        step = []
        for k, r in enumerate(front):
            if k:
                step.append((X(r.time_ms), Y(front[k - 1].rmse)))
            step.append((X(r.time_ms), Y(r.rmse)))
        if step:
            step.append((x1, step[-1][1]))
            draw.line(step, fill=(255, 200, 60), width=9, joint="curve")
        marks = []
        for knob in knob_names:
            mine = sorted((r for r in pts if r.knob == knob), key=lambda r: r.time_ms)
            if not mine:
                continue
            c = colours[knob]
            xy = [(X(r.time_ms), Y(r.rmse)) for r in mine]
            if len(xy) > 1:
                draw.line(xy, fill=c, width=3)
            for (x, y), r in zip(xy, mine):
                draw.ellipse([x - 5, y - 5, x + 5, y + 5], fill=c, outline="black")
                marks.append((x, y, r.setting + (" (= ref)" if r.rmse == 0 else ""), c))
        # Labels keep off the points too (a label under a neighbour's point loses letters).
        placed += [(x - 6, y - 6, x + 6, y + 6) for x, y, _, _ in marks]
        for x, y, text, c in marks:
            _label(draw, font, placed, x, y, text, c, (x0, y0, x1, y1))
        # Legend, right of the axes.
        lx, ly = x1 + 16, y0 + 4
        draw.text((lx, ly), "knob (points: settings)", fill="black", font=font)
        ly += 18
        for knob in knob_names:
            if not any(r.knob == knob for r in pts):
                continue
            c = colours[knob]
            draw.line([(lx, ly + 6), (lx + 26, ly + 6)], fill=c, width=2)
            draw.ellipse([lx + 8, ly + 1, lx + 18, ly + 11], fill=c, outline="black")
            draw.text((lx + 34, ly), knob, fill="black", font=font)
            ly += 18
        draw.line([(lx, ly + 6), (lx + 26, ly + 6)], fill=(255, 200, 60), width=9)
        draw.text((lx + 34, ly), "Pareto front", fill="black", font=font)
        ly += 18
        ref = next((r.reference for r in pts if r.knob != "reference"), "")
        lines = ["error against the reference:"] + textwrap.wrap(ref, 40) + [""]
        for r in rows:
            if r.scene == scene and not r.measured:
                lines += textwrap.wrap(f"{r.knob}: {r.note}", 40, subsequent_indent="  ")
        for k, text in enumerate(lines):
            draw.text((lx, ly + 8 + 14 * k), text, fill=(90, 90, 90), font=font)
        if p:
            draw.line([(0, y_off), (width, y_off)], fill=(160, 160, 160))
    img.save(path)
    return img.size


def _label(draw, font, placed, x, y, text, colour, frame):
    """Draw ``text`` beside the point (x, y) where it overlaps no label in ``placed``
    (trying right, then above and below at growing distances), and record its box."""
    w, h = draw.textlength(text, font=font), 11
    for dy in (-12, 2, -24, 14, -36, 26, -48, 38):
        for dx in (7, -7 - w):
            box = (x + dx, y + dy, x + dx + w, y + dy + h)
            inside = frame[0] <= box[0] and box[2] <= frame[2] + 40 and frame[1] <= box[1] \
                and box[3] <= frame[3]
            if inside and not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3]
                                  and b[1] < box[3] for b in placed):
                placed.append(box)
                draw.text(box[:2], text, fill=colour, font=font)
                return
    draw.text((x + 7, y - 12), text, fill=colour, font=font)
