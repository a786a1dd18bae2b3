"""Pictures of a continuous run: a PNG of the trajectory over the world and an
animated GIF, drawn with Pillow (no display, no matplotlib: ~ms per frame).

Worlds describe themselves with drawing primitives in world coordinates
(metres, y up), so this module knows no world:

* ``("rect", (x0, y0, x1, y1), fill, outline, label)``
* ``("circle", (x, y), r, fill, outline, label)``
* ``("line", [(x, y), ...], colour, width_px)``
* ``("text", (x, y), text, colour)``
* ``("robot", (x, y), heading, r, colour)``

The trajectory is coloured by the action node selected at each substep
(legend on the right), so chattering (Section IV-A) shows as alternating
colours along a back-and-forth path.
"""

from __future__ import annotations

import io
import math

from PIL import Image, ImageDraw, ImageFont

SCALE = 60            # pixels per metre
MARGIN = 24
PANEL = 270           # legend / state panel width
MAX_GIF_FRAMES = 240
PALETTE = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (140, 86, 75),
           (227, 119, 194), (23, 190, 207), (188, 189, 34), (255, 127, 14), (127, 127, 127)]


def _font(size: int = 12):
    try:
        return ImageFont.load_default(size=size)
    except TypeError:                      # Pillow without FreeType sizes
        return ImageFont.load_default()


class Canvas:
    """World-to-pixel mapping for an arena of ``w x h`` metres."""

    def __init__(self, w: float, h: float):
        self.w, self.h = w, h
        self.size = (int(w * SCALE) + 2 * MARGIN + PANEL, int(h * SCALE) + 2 * MARGIN + 20)
        self.font, self.small = _font(12), _font(10)

    def px(self, p) -> tuple[float, float]:
        return (MARGIN + p[0] * SCALE, MARGIN + 20 + (self.h - p[1]) * SCALE)

    def draw(self, d: ImageDraw.ImageDraw, prims) -> None:
        for prim in prims:
            getattr(self, "_" + prim[0])(d, *prim[1:])

    def _rect(self, d, r, fill, outline, label):
        (x0, y0), (x1, y1) = self.px((r[0], r[3])), self.px((r[2], r[1]))
        d.rectangle([x0, y0, x1, y1], fill=fill, outline=outline, width=2 if outline else 0)
        if label:
            d.text((x0 + 4, y0 + 3), label, fill=(90, 40, 20), font=self.small)

    def _circle(self, d, c, r, fill, outline, label):
        x, y = self.px(c)
        rr = r * SCALE
        d.ellipse([x - rr, y - rr, x + rr, y + rr], fill=fill, outline=outline,
                  width=2 if outline else 0)
        if label:
            d.text((x + rr + 2, y - rr - 2), label, fill=(40, 40, 90), font=self.small)

    def _line(self, d, pts, colour, width):
        d.line([self.px(p) for p in pts], fill=colour, width=width)

    def _text(self, d, p, text, colour):
        d.text(self.px(p), text, fill=colour, font=self.font)

    def _robot(self, d, c, heading, r, colour):
        x, y = self.px(c)
        rr = r * SCALE
        d.ellipse([x - rr, y - rr, x + rr, y + rr], fill=colour, outline=(20, 30, 80), width=2)
        d.line([(x, y), (x + rr * 1.6 * math.cos(heading), y - rr * 1.6 * math.sin(heading))],
               fill=(20, 30, 80), width=3)


def _colours(tree, nodes) -> dict:
    """A colour per action node, in the order nodes first appear."""
    out: dict = {}
    for k in nodes:
        if k is not None and k not in out:
            out[k] = PALETTE[len(out) % len(PALETTE)]
    return out


def _legend(canvas: Canvas, d, tree, colours: dict, top: int) -> int:
    x = canvas.size[0] - PANEL + 8
    for k, c in colours.items():
        d.line([(x, top + 7), (x + 22, top + 7)], fill=c, width=4)
        d.text((x + 28, top), "%s (node %d)" % (tree.label(k), k), fill=(0, 0, 0), font=canvas.small)
        top += 16
    return top


def _path_segments(run, colours):
    """Consecutive runs of the robot path with one node each."""
    segs, cur, node = [], [], None
    for x, y, k in run.path:
        if k != node and cur:
            segs.append((node, cur + [(x, y)]))
            cur = []
        node = k
        cur.append((x, y))
    if cur:
        segs.append((node, cur))
    return segs


def trajectory_png(run, world, tree, title: str) -> bytes:
    """The whole run: the world, the robot's path coloured by action, the
    object's path, the start (faded) and end configurations."""
    canvas = Canvas(world.w, world.h)
    img = Image.new("RGB", canvas.size, (255, 255, 255))
    d = ImageDraw.Draw(img)
    canvas.draw(d, world.scene())
    colours = _colours(tree, [k for _, _, k in run.path])
    if len(run.object_path) > 1:
        d.line([canvas.px(p) for p in run.object_path], fill=(255, 170, 60), width=2)
    for k, pts in _path_segments(run, colours):
        if len(pts) > 1:
            d.line([canvas.px(p) for p in pts], fill=colours.get(k, (0, 0, 0)), width=3)
    if run.frames:
        first = [p for p in run.frames[0][3] if p[0] in ("robot", "circle")]
        canvas.draw(d, [_faded(p) for p in first])
        canvas.draw(d, run.frames[-1][3])
    d.text((MARGIN, 4), title, fill=(0, 0, 0), font=canvas.font)
    top = _legend(canvas, d, tree, colours, MARGIN + 20)
    d.text((canvas.size[0] - PANEL + 8, top + 8), "faded: start; solid: end", fill=(90, 90, 90),
           font=canvas.small)
    buf = io.BytesIO()
    img.save(buf, format="PNG", optimize=False)
    return buf.getvalue()


def _faded(p):
    def fade(c):
        return None if c is None else tuple(int(v + (255 - v) * 0.6) for v in c)
    if p[0] == "robot":
        return ("robot", p[1], p[2], p[3], fade(p[4]))
    return ("circle", p[1], p[2], fade(p[3]), fade(p[4]), None)


def run_gif(run, world, tree, title: str, speedup: float = 4.0) -> bytes:
    """An animation of the run: per frame the world, the path so far, the
    moving parts, and a panel with the tick, the selected action and the
    measured conditions."""
    canvas = Canvas(world.w, world.h)
    base = Image.new("RGB", canvas.size, (255, 255, 255))
    canvas.draw(ImageDraw.Draw(base), world.scene())
    colours = _colours(tree, [k for _, _, k in run.path])
    frames = run.frames
    stride = max(1, math.ceil(len(frames) / MAX_GIF_FRAMES))
    chosen = frames[::stride]
    if frames and chosen[-1] is not frames[-1]:
        chosen.append(frames[-1])
    per_frame = run.dt / max(1, len(frames) / max(1, len(run.ticks))) * stride
    duration = max(20, int(round(1000 * per_frame / speedup)))
    trail = base.copy()
    td = ImageDraw.Draw(trail)
    subs_per_tick = max(1, len(run.path) // max(1, run.control_ticks()))
    drawn = 0
    model = tree.model
    images = []
    for idx, t, k, prims in chosen:
        upto = min(len(run.path), int(round(t / run.dt * subs_per_tick)))
        for j in range(max(1, drawn), upto):
            a, b = run.path[j - 1], run.path[j]
            td.line([canvas.px(a[:2]), canvas.px(b[:2])], fill=colours.get(b[2], (0, 0, 0)), width=3)
        drawn = max(drawn, upto)
        img = trail.copy()
        d = ImageDraw.Draw(img)
        canvas.draw(d, prims)
        tick = run.ticks[idx]
        d.text((MARGIN, 4), "%s   tick %d   t = %.1f s" % (title, idx, t), fill=(0, 0, 0), font=canvas.font)
        x, y = canvas.size[0] - PANEL + 8, MARGIN + 20
        label = tree.describe(k) if k is not None else tick.status.upper()
        d.text((x, y), label, fill=colours.get(k, (0, 0, 0)), font=canvas.font)
        y += 22
        for i, (cid, lab) in enumerate(model.conditions.items()):
            on = bool(tick.state >> i & 1)
            d.text((x, y), ("[x] " if on else "[ ] ") + lab, fill=(0, 110, 0) if on else (150, 150, 150),
                   font=canvas.small)
            y += 14
        images.append(img.convert("P", palette=Image.Palette.ADAPTIVE, colors=64))
    buf = io.BytesIO()
    if not images:
        images = [base.convert("P", palette=Image.Palette.ADAPTIVE, colors=64)]
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=duration,
                   loop=0, optimize=False, disposal=1)
    return buf.getvalue()
