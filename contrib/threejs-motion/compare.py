#!/usr/bin/env python3
"""Silhouette comparison: inkgraph render vs three.js mask.
mask(inkgraph) = |pixel - corner pixel| > 8/255 on some channel; mask(three) = R > 127.
Reports: cropped IoU (each mask cropped to its bbox, scaled so the longer side is 200 px,
both placed into the same 200x200 box anchored at the top-left... centred), bbox aspects,
and uncropped IoU (same camera when frame=clip)."""
import sys, json
import numpy as np
from PIL import Image

def ink_mask(p):
    a = np.asarray(Image.open(p).convert('RGB')).astype(int)
    bg = a[0, 0]
    return (np.abs(a - bg) > 8).any(axis=2)

def three_mask(p):
    a = np.asarray(Image.open(p).convert('RGB')).astype(int)
    return a[..., 0] > 127

def bbox(m):
    ys, xs = np.nonzero(m)
    return xs.min(), ys.min(), xs.max() + 1, ys.max() + 1

def norm(m, L=200):
    x0, y0, x1, y1 = bbox(m)
    c = m[y0:y1, x0:x1]
    h, w = c.shape
    s = L / max(w, h)
    W, H = max(1, round(w * s)), max(1, round(h * s))
    im = Image.fromarray((c * 255).astype(np.uint8)).resize((W, H), Image.BILINEAR)
    out = np.zeros((L, L), bool)
    out[(L - H) // 2:(L - H) // 2 + H, (L - W) // 2:(L - W) // 2 + W] = np.asarray(im) >= 128
    return out

def dilate(m, r=1):
    out = m.copy()
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            out |= np.roll(np.roll(m, dy, 0), dx, 1)
    return out

def beyond(a, b, r=1):
    """Pixels of a xor b farther than r px (Chebyshev) from the other mask."""
    return int((a & ~dilate(b, r)).sum() + (b & ~dilate(a, r)).sum())

def maxdist(a, b, R=40):
    """Largest Chebyshev distance from a xor-pixel to the other mask (capped at R)."""
    for r in range(0, R + 1):
        if beyond(a, b, r) == 0:
            return r
    return R

def iou(a, b):
    return (a & b).sum() / max(1, (a | b).sum())

def diff_img(a, b):
    # white: both; red: inkgraph only; cyan: three.js only
    h, w = a.shape
    d = np.zeros((h, w, 3), np.uint8)
    d[a & b] = (255, 255, 255)
    d[a & ~b] = (255, 40, 40)
    d[~a & b] = (0, 200, 255)
    return d

def sheet(ink_png, three_png, a, b, out, scale=2):
    ink = Image.open(ink_png).convert('RGB')
    thr = Image.open(three_png).convert('RGB')
    parts = [ink, thr, Image.fromarray(diff_img(a, b))]
    parts += [Image.fromarray(diff_img(norm(a, 256), norm(b, 256)))]
    W = sum(p.width for p in parts) + 4 * (len(parts) - 1)
    s = Image.new('RGB', (W, 256), (60, 60, 60))
    x = 0
    for p in parts:
        s.paste(p, (x, 0)); x += p.width + 4
    s.save(out)

if __name__ == '__main__':
    ink_png, three_png, out = sys.argv[1:4]
    a, b = ink_mask(ink_png), three_mask(three_png)
    ba, bb = bbox(a), bbox(b)
    asp = lambda q: (q[2] - q[0]) / (q[3] - q[1])
    r = dict(ink=ink_png, three=three_png,
             iou_uncropped=round(float(iou(a, b)), 4),
             iou_cropped=round(float(iou(norm(a), norm(b))), 4),
             ink_bbox=[int(v) for v in ba], three_bbox=[int(v) for v in bb],
             ink_aspect=round(asp(ba), 4), three_aspect=round(asp(bb), 4),
             ink_px=int(a.sum()), three_px=int(b.sum()),
             ink_only=int((a & ~b).sum()), three_only=int((~a & b).sum()),
             beyond_1px=beyond(a, b, 1), max_dist_px=maxdist(a, b))
    sheet(ink_png, three_png, a, b, out)
    print(json.dumps(r))
