"""The error budget's inner loops, compiled (numba): one (light, ground box) pair costs a few dozen nanoseconds
instead of half a microsecond of numpy temporaries, so binning 1024 lights at 1280x720 takes milliseconds.

The bounds themselves are explained in lighteditor.maths.budget's docstring; this module holds their only copy.
Lights and boxes arrive packed as rows of float64 (LIGHT_* and BOX_* columns) to keep the signatures short.
Every kernel called from Python is nogil: budget.py runs pieces on threads, and the editor bins off the UI thread,
whose frames would otherwise wait for Python's lock as long as a kernel runs.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numba import njit
from numba.core import config as numba_config

from lighteditor.maths.kernel_cache import kernel_folder, point_numba_at
from lighteditor.scene import falloff
from lighteditor.scene.falloff import ATTENUATION_FLOOR, attenuation_polynomial, lit_sum

FOLDER = kernel_folder((Path(__file__), Path(falloff.__file__)))  # falloff: its formulas and floor are inlined
_PREVIOUS_FOLDER = point_numba_at(FOLDER)
CACHE = FOLDER is not None

# Columns of a packed light row.
LIGHT_X, LIGHT_Y, LIGHT_Z, LIGHT_CONSTANT, LIGHT_LINEAR, LIGHT_EXP = 0, 1, 2, 3, 4, 5
LIGHT_AMBIENT, LIGHT_DIFFUSE, LIGHT_CHANNEL, LIGHT_RED = 6, 7, 8, 9  # red, green, blue: 9, 10, 11
LIGHT_COLUMNS = 12
# Columns of a packed box row: the box (x0, z0, x1, z1), its centre on the plane, half its diagonal, the unit
# direction from its centre towards the eye, and the sine and cosine of the eye's cone over it.
BOX_X0, BOX_Z0, BOX_X1, BOX_Z1, BOX_CX, BOX_CY, BOX_CZ, BOX_RADIUS = 0, 1, 2, 3, 4, 5, 6, 7
BOX_EYE_X, BOX_EYE_Y, BOX_EYE_Z, BOX_EYE_SIN, BOX_EYE_COS = 8, 9, 10, 11, 12
BOX_COLUMNS = 13

# Columns of a light tree's node row (lighteditor.maths.light_tree): its lights' box, per channel (RGB, then 1 for
# the colourless sum) the sums of the colour, of colour x ambient and of colour x diffuse intensity, and the
# smallest and largest attenuation coefficients.
NODE_X0, NODE_Y0, NODE_Z0, NODE_X1, NODE_Y1, NODE_Z1 = 0, 1, 2, 3, 4, 5
NODE_WEIGHT, NODE_AMBIENT, NODE_DIFFUSE = 6, 10, 14  # four columns each
NODE_CONSTANT, NODE_LINEAR, NODE_EXP, NODE_CONSTANT_MAX, NODE_LINEAR_MAX, NODE_EXP_MAX = 18, 19, 20, 21, 22, 23
NODE_COLUMNS = 24

SLACK = 1e-9  # added to every bound of s: float rounding stays on the safe side
SAFETY = 1.0 - 1e-9  # the budget as compared: sums are rounded too
LOW_SAFETY = 1.0 - 1e-9  # lower bounds are rounded down by as much


@njit(cache=CACHE, error_model="numpy", inline="always")
def cone_sine(radius: float, distance: float) -> float:
    """Sine of the half-angle a ball of `radius` subtends at `distance`: 1 (every direction) when within it."""
    return radius / distance if radius < distance else 1.0


@njit(cache=CACHE, error_model="numpy", nogil=True)
def cone_sines(radius: np.ndarray, distance: np.ndarray) -> np.ndarray:
    return np.array([cone_sine(radius[k], distance[k]) for k in range(len(radius))])


_polynomial = njit(cache=CACHE)(attenuation_polynomial)  # the formulas' one copy, compiled
_lit_sum = njit(cache=CACHE)(lit_sum)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _light_over(ambient: float, diffuse: float, diffuse_factor: float, specular: float, specular_factor: float,
                constant: float, linear: float, exp: float, distance: float) -> float:
    """The light's value before its colour (falloff.lit_sum over the floored falloff.attenuation_polynomial)."""
    return (_lit_sum(ambient, diffuse, diffuse_factor, specular, specular_factor)
            / max(_polynomial(constant, linear, exp, distance), ATTENUATION_FLOOR))


@njit(cache=CACHE, error_model="numpy", inline="always")
def _power(base: float, exponent: float) -> float:
    """base ** exponent for bases in [0, 1]; by squaring where the exponent is a small whole number (the usual
    specular powers: several times faster than pow, and exact to a few ulps, which SLACK covers)."""
    if exponent >= 1.0 and exponent <= 256.0 and exponent == math.floor(exponent):
        k = int(exponent)
        result, square = 1.0, base
        while k:
            if k & 1:
                result *= square
            k >>= 1
            square *= square
        return result
    return math.pow(base, exponent)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _specular_range(lights: np.ndarray, j: int, boxes: np.ndarray, c: int, h: float, power: float,
                    with_low: bool) -> tuple[float, float, float]:
    """Bounds of s^p over the box (least, largest), and the upper bound of s they come from: s = dot(V, R), V
    towards the eye, R the mirror image's ray.

    Every point of a box lies within `radius` of its centre c, so the direction from a point X to any of them is
    within beta = asin(radius / |c - X|) of the direction to c (every direction where X is within the ball).
    With theta the angle between V and R at the centre, every angle between a V and an R lies within
    theta -+ (beta_eye + beta_light): s <= cos(theta - beta) (1 where that is <= 0), s >= cos(theta + beta)
    while that is below 90 degrees, else 0. Sines and cosines only: no inverse trigonometry.
    """
    return _specular_over(boxes, c, boxes[c, BOX_CX] - lights[j, LIGHT_X], h, boxes[c, BOX_CZ] - lights[j, LIGHT_Z],
                          0.0, power, with_low)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _specular_over(boxes: np.ndarray, c: int, rx: float, h: float, rz: float, spread: float, power: float,
                   with_low: bool) -> tuple[float, float, float]:
    """_specular_range's bound for R = (rx, h, rz) at the box's centre, each light within `spread` of where R
    starts (0 for one light; a light tree's node: its lights' ball): R then varies by at most the box's radius
    plus spread, so that sum is the radius of the light's cone."""
    distance = math.sqrt(rx * rx + h * h + rz * rz)
    if distance > 0.0:
        cos_theta = (boxes[c, BOX_EYE_X] * rx + boxes[c, BOX_EYE_Y] * h + boxes[c, BOX_EYE_Z] * rz) / distance
        cos_theta = min(max(cos_theta, -1.0), 1.0)
    else:
        cos_theta = 1.0
    sin_theta = math.sqrt(1.0 - cos_theta * cos_theta)
    light_sin = cone_sine(boxes[c, BOX_RADIUS] + spread, distance)
    light_cos = math.sqrt(1.0 - light_sin * light_sin)
    eye_sin, eye_cos = boxes[c, BOX_EYE_SIN], boxes[c, BOX_EYE_COS]
    sin_beta = eye_sin * light_cos + eye_cos * light_sin  # beta = beta_eye + beta_light, in [0, pi]
    cos_beta = eye_cos * light_cos - eye_sin * light_sin
    anywhere = eye_sin >= 1.0 or light_sin >= 1.0  # the eye or the mirror image within the box's ball
    # theta <= beta: the cones overlap, s may reach 1
    overlap = cos_theta >= cos_beta or anywhere
    s = 1.0 if overlap else min(cos_theta * cos_beta + sin_theta * sin_beta + SLACK, 1.0)
    high = _power(s, power) if s > 0.0 else 0.0
    if not with_low:
        return 0.0, high, s
    cos_sum = cos_theta * cos_beta - sin_theta * sin_beta - SLACK  # theta + beta below 90 degrees exactly where
    sin_sum = sin_theta * cos_beta + cos_theta * sin_beta  # its cosine is > 0 and its sine >= 0
    low = _power(cos_sum, power) if cos_sum > 0.0 and sin_sum >= 0.0 and not anywhere else 0.0
    return low, high, s


@njit(cache=CACHE, error_model="numpy", inline="always")
def _farthest(lights: np.ndarray, j: int, boxes: np.ndarray, c: int, h: float) -> float:
    """The distance from the light (h above the plane) to the box's farthest corner."""
    far_x = max(abs(boxes[c, BOX_X0] - lights[j, LIGHT_X]), abs(boxes[c, BOX_X1] - lights[j, LIGHT_X]))
    far_z = max(abs(boxes[c, BOX_Z0] - lights[j, LIGHT_Z]), abs(boxes[c, BOX_Z1] - lights[j, LIGHT_Z]))
    return math.sqrt(far_x * far_x + far_z * far_z + h * h)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _nearest(lights: np.ndarray, j: int, boxes: np.ndarray, c: int, h: float) -> float:
    """The distance from the light (h above the plane) to the box's nearest point."""
    x, z = lights[j, LIGHT_X], lights[j, LIGHT_Z]
    dx = max(max(boxes[c, BOX_X0] - x, x - boxes[c, BOX_X1]), 0.0)
    dz = max(max(boxes[c, BOX_Z0] - z, z - boxes[c, BOX_Z1]), 0.0)
    return math.sqrt(dx * dx + dz * dz + h * h)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _factors(lights: np.ndarray, j: int, boxes: np.ndarray, c: int, specular: float, power: float, plane_y: float,
             with_low: bool) -> tuple[float, float, float, float, float, float, float]:
    """(nearest, farthest, diffuse low, diffuse high, s^p low, s^p high, the largest s where the highlight is
    added, else 0) of the light over the box: the distances
    bound the attenuation and the diffuse factor h / d (both monotonic in the distance), and the shader adds
    neither the diffuse term nor the highlight where N.L <= 0 (a light below the plane). with_low=False leaves
    the far side's at 0."""
    h = lights[j, LIGHT_Y] - plane_y
    nearest = _nearest(lights, j, boxes, c, h)
    on_light = nearest == 0.0  # the light on the surface: it shines straight down the normal
    lit = h >= 0.0 or on_light  # below the plane only the ambient term reaches the ground
    if specular > 0.0:
        specular_low, specular_high, cosine = _specular_range(lights, j, boxes, c, h, power, with_low)
    else:
        specular_low = specular_high = cosine = 0.0
    diffuse_high = (1.0 if on_light else min(max(h / nearest, 0.0), 1.0)) if lit else 0.0
    if not lit:
        specular_high = cosine = 0.0
    if not with_low:
        return nearest, 0.0, 0.0, diffuse_high, 0.0, specular_high, cosine
    farthest = _farthest(lights, j, boxes, c, h)
    above = h > 0.0  # at the far side the factors at their least (no highlight where h <= 0)
    diffuse_low = min(max(h / farthest, 0.0), 1.0) if above else 0.0
    return nearest, farthest, diffuse_low, diffuse_high, specular_low if above else 0.0, specular_high, cosine


@njit(cache=CACHE, error_model="numpy", inline="always")
def light_range(lights: np.ndarray, j: int, boxes: np.ndarray, c: int, specular: float, power: float, plane_y: float,
                with_low: bool) -> tuple[float, float]:
    """(low, high): the light's (Ka + Kd * diffuse factor + Ks * s^p) / attenuation over the box, before its
    colour and the texture, at the box's nearest and farthest points with _factors' bounds. with_low=False
    leaves low at 0 (the skip-only bound)."""
    nearest, farthest, diffuse_low, diffuse_high, specular_low, specular_high, _ = _factors(
        lights, j, boxes, c, specular, power, plane_y, with_low)
    constant, linear, exp = lights[j, LIGHT_CONSTANT], lights[j, LIGHT_LINEAR], lights[j, LIGHT_EXP]
    ambient, diffuse = lights[j, LIGHT_AMBIENT], lights[j, LIGHT_DIFFUSE]
    high = _light_over(ambient, diffuse, diffuse_high, specular, specular_high, constant, linear, exp, nearest)
    if not with_low:
        return 0.0, high
    low = _light_over(ambient, diffuse, diffuse_low, specular, specular_low, constant, linear, exp, farthest)
    return min(low * LOW_SAFETY, high), high


@njit(cache=CACHE, error_model="numpy", inline="always")
def highlight_range(lights: np.ndarray, j: int, boxes: np.ndarray, c: int, specular: float, power: float,
                    plane_y: float) -> tuple[float, float]:
    """(low, high) of the light's highlight alone, Ks * s^p / attenuation, over the box: light_range's terms."""
    if specular <= 0.0:
        return 0.0, 0.0
    nearest, farthest, _, _, specular_low, specular_high, _ = _factors(lights, j, boxes, c, specular, power,
                                                                       plane_y, True)
    constant, linear, exp = lights[j, LIGHT_CONSTANT], lights[j, LIGHT_LINEAR], lights[j, LIGHT_EXP]
    high = _light_over(0.0, 0.0, 0.0, specular, specular_high, constant, linear, exp, nearest)
    low = _light_over(0.0, 0.0, 0.0, specular, specular_low, constant, linear, exp, farthest)
    return min(low * LOW_SAFETY, high), high


@njit(cache=CACHE, error_model="numpy", inline="always")
def node_range(nodes: np.ndarray, k: int, boxes: np.ndarray, c: int, specular: float, power: float, plane_y: float,
               low: np.ndarray, high: np.ndarray) -> float:
    """light_range for every light of a light tree's node k at once (lighteditor.maths.light_tree): per channel (RGB,
    and the colourless sum fourth), low[ch] and high[ch] bound the sum of its lights' contributions over the box;
    returns the cost of adding that sum at the middle of its range (half the widest RGB width).

    Each light's value is (Ka + Kd * D + Ks * S) / A with D, S and A bounded over the pairs of a point of the box
    and a point of the node's box: A (increasing in the distance and in each coefficient, none negative) lies
    within the smallest coefficients at the nearest distance and the largest at the farthest; D = h / d rises
    with the height and falls with the distance on the plane; S by _specular_over with the node's ball. Summed
    with the colour, sum C Ka and sum C Kd (the node's weighted sums) give the channel's bounds."""
    h0, h1 = nodes[k, NODE_Y0] - plane_y, nodes[k, NODE_Y1] - plane_y
    dx = max(max(boxes[c, BOX_X0] - nodes[k, NODE_X1], nodes[k, NODE_X0] - boxes[c, BOX_X1]), 0.0)
    dz = max(max(boxes[c, BOX_Z0] - nodes[k, NODE_Z1], nodes[k, NODE_Z0] - boxes[c, BOX_Z1]), 0.0)
    fx = max(abs(boxes[c, BOX_X1] - nodes[k, NODE_X0]), abs(nodes[k, NODE_X1] - boxes[c, BOX_X0]))
    fz = max(abs(boxes[c, BOX_Z1] - nodes[k, NODE_Z0]), abs(nodes[k, NODE_Z1] - boxes[c, BOX_Z0]))
    near_plane, far_plane = dx * dx + dz * dz, fx * fx + fz * fz  # squared distances along the plane
    gap = max(max(h0, -h1), 0.0)
    nearest = math.sqrt(near_plane + gap * gap)
    tallest = max(abs(h0), abs(h1))
    farthest = math.sqrt(far_plane + tallest * tallest)
    # As _factors: below the plane only the ambient term reaches it; a light on the surface shines straight down.
    if h1 < 0.0:
        diffuse_high = 0.0
    elif nearest == 0.0:
        diffuse_high = 1.0
    else:
        diffuse_high = min(max(h1 / math.sqrt(near_plane + h1 * h1), 0.0), 1.0)
    diffuse_low = min(max(h0 / math.sqrt(far_plane + h0 * h0), 0.0), 1.0) if h0 > 0.0 else 0.0
    specular_low = specular_high = 0.0
    if specular > 0.0:
        mx = 0.5 * (nodes[k, NODE_X0] + nodes[k, NODE_X1])
        my = 0.5 * (nodes[k, NODE_Y0] + nodes[k, NODE_Y1])
        mz = 0.5 * (nodes[k, NODE_Z0] + nodes[k, NODE_Z1])
        ex, ey, ez = nodes[k, NODE_X1] - mx, nodes[k, NODE_Y1] - my, nodes[k, NODE_Z1] - mz
        spread = math.sqrt(ex * ex + ey * ey + ez * ez)
        specular_low, specular_high, _ = _specular_over(boxes, c, boxes[c, BOX_CX] - mx, my - plane_y,
                                                        boxes[c, BOX_CZ] - mz, spread, power, True)
        if h1 < 0.0:
            specular_high = 0.0
        if not h0 > 0.0:
            specular_low = 0.0
    cost = 0.0
    for ch in range(4):
        weight = nodes[k, NODE_WEIGHT + ch]
        up = _light_over(nodes[k, NODE_AMBIENT + ch], nodes[k, NODE_DIFFUSE + ch], diffuse_high, specular * weight,
                         specular_high, nodes[k, NODE_CONSTANT], nodes[k, NODE_LINEAR], nodes[k, NODE_EXP], nearest)
        down = _light_over(nodes[k, NODE_AMBIENT + ch], nodes[k, NODE_DIFFUSE + ch], diffuse_low, specular * weight,
                           specular_low, nodes[k, NODE_CONSTANT_MAX], nodes[k, NODE_LINEAR_MAX],
                           nodes[k, NODE_EXP_MAX], farthest)
        low[ch], high[ch] = min(down * LOW_SAFETY, up), up
        if ch < 3:
            cost = max(cost, (up - low[ch]) * 0.5)
    return cost


@njit(cache=CACHE, error_model="numpy", inline="always")
def light_value(lights: np.ndarray, j: int, x: float, z: float, plane_y: float, eye: np.ndarray, specular: float,
                power: float) -> float:
    """The light's exact (Ka + Kd * D + Ks * S) / attenuation at the ground point (x, plane_y, z), before its
    colour and the texture, as lighting.fs and the float64 reference compute it (a bilinear far light's corners)."""
    ux, uy, uz = _towards_eye(x, plane_y, z, eye)
    return light_value_seen(lights, j, x, z, plane_y, ux, uy, uz, specular, power)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _towards_eye(x: float, y: float, z: float, eye: np.ndarray) -> tuple[float, float, float]:
    """The unit vector from (x, y, z) towards the eye; zeros where the eye is on the point (no highlight: s = 0)."""
    ux, uy, uz = eye[0] - x, eye[1] - y, eye[2] - z
    to_eye = math.sqrt(ux * ux + uy * uy + uz * uz)
    if to_eye > 0.0:
        return ux / to_eye, uy / to_eye, uz / to_eye
    return 0.0, 0.0, 0.0


@njit(cache=CACHE, error_model="numpy", inline="always")
def light_value_seen(lights: np.ndarray, j: int, x: float, z: float, plane_y: float, ux: float, uy: float,
                     uz: float, specular: float, power: float) -> float:
    """light_value given (ux, uy, uz), the unit vector from the point towards the eye (zeros where the eye is on
    it): the same for every light at a point, so a box's corners work it out once (corner_views)."""
    lx, ly, lz = x - lights[j, LIGHT_X], plane_y - lights[j, LIGHT_Y], z - lights[j, LIGHT_Z]
    distance = math.sqrt(lx * lx + ly * ly + lz * lz)
    if distance > 0.0:
        inverse = 1.0 / distance
        lx, ly, lz = lx * inverse, ly * inverse, lz * inverse
    else:  # a light on the surface shines straight down the normal
        lx, ly, lz = 0.0, -1.0, 0.0
    diffuse_factor = -ly
    strength = lights[j, LIGHT_AMBIENT]
    if diffuse_factor > 0.0:
        strength += lights[j, LIGHT_DIFFUSE] * diffuse_factor
        if specular > 0.0:
            # reflect(L, N) with N = +y flips L's y; L is unit, so is its reflection
            s = ux * lx - uy * ly + uz * lz
            if s > 0.0:
                strength += specular * _power(s, power)
    return strength / max(_polynomial(lights[j, LIGHT_CONSTANT], lights[j, LIGHT_LINEAR], lights[j, LIGHT_EXP],
                                      distance), ATTENUATION_FLOOR)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _peak(m: float, a: float, b: float) -> float:
    """The largest s^a (1 - s^2)^b for s in [0, m] (a >= 0, b > 0): it rises up to s^2 = a / (a + 2b) and falls
    after, so it is at the smaller of m and that point (rounded up by SLACK, as every bound of s)."""
    s = min(m, math.sqrt(a / (a + 2.0 * b)))
    rest = max(1.0 - s * s, 0.0)
    # the two exponents _curvature_from asks for without pow (a few ulps, which the rounding up covers)
    lowered = rest if b == 1.0 else (math.sqrt(rest) if b == 0.5 else math.pow(rest, b))
    return _power(s, a) * lowered * (1.0 + 1e-12) + SLACK


@njit(cache=CACHE, error_model="numpy", inline="always")
def curvature_cost(lights: np.ndarray, j: int, boxes: np.ndarray, c: int, specular: float, power: float,
                   plane_y: float, eye: np.ndarray) -> float:
    """Bound of how far the bilinear interpolation of the light's exact values at the box's four corners is from
    the light over the box, before its colour and the texture (_curvature_from with the box's nearest distance
    and highlight bound)."""
    nearest, _, _, _, _, _, cosine = _factors(lights, j, boxes, c, specular, power, plane_y, False)
    return _curvature_from(lights, j, boxes, c, specular, power, plane_y, eye, nearest, cosine)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _curvature_from(lights: np.ndarray, j: int, boxes: np.ndarray, c: int, specular: float, power: float,
                    plane_y: float, eye: np.ndarray, d: float, m: float) -> float:
    """curvature_cost given the light's nearest distance d to the box and m, the bound of s over it where the
    highlight is added (0 where it is not: _factors).

    The interpolation along x, then along z, is each off by at most its edge^2 / 8 times the second derivative
    along it, so the bilinear one by (dx^2 + dz^2) / 8 times a bound H of the light's second derivative along a
    ground axis anywhere in the box. inf where H is not bounded here (the light at or below the plane or on the
    box, a negative coefficient, the attenuation's floor reached, the eye on the box, a highlight with a power
    below 2, whose second derivative is unbounded where s = 0).

    With d >= d_n the distance to the light, h its height, A the attenuation polynomial (no coefficient
    negative, so A' = kl + 2 ke d <= 2A/d and 2 ke <= 2A/d^2), d' (unit speed along the plane) at most 1 and
    d'' <= 1/d: for Q = 1/A, |Q'| <= 2/(dA), |Q''| <= 12/(d^2 A); for D = h/d, |D'| <= h/d^2, |D''| <= 3h/d^3;
    the unit vectors u (towards the eye) and v (the mirror image's ray) turn at most 1/L and 1/d and bend at most
    4/L^2 and 4/d^2. s = u.v: as u' is normal to u, u'.v = u'.(v - s u), and |v - s u| = sqrt(1 - s^2), so
    |s'| <= a1 sqrt(1 - s^2) with a1 = 1/L + 1/d; and s'' = u''.v + 2 u'.v' + u.v'' with u.u'' = -|u'|^2, so
    |s''| <= a1^2 + b2 sqrt(1 - s^2) with b2 = 4/L^2 + 4/d^2. S = s^p (p >= 2, s in [0, m]): |S'| <= p a1
    max s^(p-1) sqrt(1 - s^2), |S''| <= p (p-1) a1^2 max s^(p-2) (1 - s^2) + p (m^(p-1) a1^2 + b2 max s^(p-1)
    sqrt(1 - s^2)), the maxima over [0, m] (_peak). Each product's second derivative is bounded by Leibniz's
    rule; every bound falls with d and L, so d_n and L_n (the nearest distances to the box) bound them over it."""
    h = lights[j, LIGHT_Y] - plane_y
    constant, linear, exp = lights[j, LIGHT_CONSTANT], lights[j, LIGHT_LINEAR], lights[j, LIGHT_EXP]
    if not h > 0.0 or constant < 0.0 or linear < 0.0 or exp < 0.0:
        return np.inf
    a = _polynomial(constant, linear, exp, d)
    if not d > 0.0 or not a > ATTENUATION_FLOOR:
        return np.inf
    q, q1, q2 = 1.0 / a, 2.0 / (d * a), 12.0 / (d * d * a)
    bound = lights[j, LIGHT_AMBIENT] * q2
    diffuse_factor = min(h / d, 1.0)
    d1, d2 = h / (d * d), 3.0 * h / (d * d * d)
    bound += lights[j, LIGHT_DIFFUSE] * (d2 * q + 2.0 * d1 * q1 + diffuse_factor * q2)
    if specular > 0.0 and m > 0.0:
        if not power >= 2.0:
            return np.inf
        ex = max(max(boxes[c, BOX_X0] - eye[0], eye[0] - boxes[c, BOX_X1]), 0.0)
        ez = max(max(boxes[c, BOX_Z0] - eye[2], eye[2] - boxes[c, BOX_Z1]), 0.0)
        ey = eye[1] - plane_y
        eye_near = math.sqrt(ex * ex + ey * ey + ez * ez)
        if not eye_near > 0.0:
            return np.inf
        a1 = 1.0 / eye_near + 1.0 / d
        b2 = 4.0 / (eye_near * eye_near) + 4.0 / (d * d)
        top = _power(m, power - 1.0)  # m^(p-1)
        bent = _peak(m, power - 2.0, 1.0)  # largest s^(p-2) (1 - s^2) for s in [0, m]
        turned = _peak(m, power - 1.0, 0.5)  # largest s^(p-1) sqrt(1 - s^2)
        s1 = power * turned * a1
        s2 = power * (power - 1.0) * bent * a1 * a1 + power * (top * a1 * a1 + turned * b2)
        bound += specular * (s2 * q + 2.0 * s1 * q1 + top * m * q2)
    dx, dz = boxes[c, BOX_X1] - boxes[c, BOX_X0], boxes[c, BOX_Z1] - boxes[c, BOX_Z0]
    return bound * (dx * dx + dz * dz) * 0.125 * (1.0 + 1e-9)


@njit(cache=CACHE, error_model="numpy", inline="always")
def light_range_and_curvature(lights: np.ndarray, j: int, boxes: np.ndarray, c: int, specular: float, power: float,
                              plane_y: float, eye: np.ndarray, trivial: float) -> tuple[float, float, float]:
    """(low, high) as light_range (with its low) and curvature_cost, sharing the distance and highlight bounds;
    the curvature is not worked out (inf) where the light's constant costs at most `trivial`."""
    nearest, farthest, diffuse_low, diffuse_high, specular_low, specular_high, cosine = _factors(
        lights, j, boxes, c, specular, power, plane_y, True)
    constant, linear, exp = lights[j, LIGHT_CONSTANT], lights[j, LIGHT_LINEAR], lights[j, LIGHT_EXP]
    ambient, diffuse = lights[j, LIGHT_AMBIENT], lights[j, LIGHT_DIFFUSE]
    high = _light_over(ambient, diffuse, diffuse_high, specular, specular_high, constant, linear, exp, nearest)
    low = _light_over(ambient, diffuse, diffuse_low, specular, specular_low, constant, linear, exp, farthest)
    low = min(low * LOW_SAFETY, high)
    if lights[j, LIGHT_CHANNEL] * (high - low) * 0.5 <= trivial:
        return low, high, np.inf
    return low, high, _curvature_from(lights, j, boxes, c, specular, power, plane_y, eye, nearest, cosine)


@njit(cache=CACHE, error_model="numpy", inline="always")
def corner_views(boxes: np.ndarray, c: int, plane_y: float, eye: np.ndarray, views: np.ndarray) -> None:
    """Per corner of box c ((x0, z0), (x1, z0), (x0, z1), (x1, z1)), its x, z and the unit vector towards the eye
    (light_value's), into views (4 x 5): what add_corners shares between the lights."""
    for corner in range(4):
        x = boxes[c, BOX_X1] if corner & 1 else boxes[c, BOX_X0]
        z = boxes[c, BOX_Z1] if corner & 2 else boxes[c, BOX_Z0]
        ux, uy, uz = _towards_eye(x, plane_y, z, eye)
        views[corner, 0], views[corner, 1] = x, z
        views[corner, 2], views[corner, 3], views[corner, 4] = ux, uy, uz


@njit(cache=CACHE, error_model="numpy", inline="always")
def add_corners(lights: np.ndarray, j: int, views: np.ndarray, plane_y: float, specular: float, power: float,
                corners: np.ndarray, c: int) -> None:
    """Adds the light's exact value (RGB, and colourless fourth) at the box's corners (views: corner_views') to
    corners[c] (4 corners by 4 channels)."""
    for corner in range(4):
        value = light_value_seen(lights, j, views[corner, 0], views[corner, 1], plane_y, views[corner, 2],
                                 views[corner, 3], views[corner, 4], specular, power)
        for channel in range(3):
            corners[c, corner, channel] += value * lights[j, LIGHT_RED + channel]
        corners[c, corner, 3] += value


@njit(cache=CACHE, error_model="numpy", nogil=True)
def pair_ranges(lights: np.ndarray, boxes: np.ndarray, box_of: np.ndarray, light_of: np.ndarray,
                specular: float, power: float, plane_y: float, with_low: bool) -> tuple[np.ndarray, np.ndarray]:
    """light_range for each pair (box_of[k], light_of[k])."""
    low, high = np.zeros(len(box_of)), np.zeros(len(box_of))
    for k in range(len(box_of)):
        low[k], high[k] = light_range(lights, light_of[k], boxes, box_of[k], specular, power, plane_y, with_low)
    return low, high


@njit(cache=CACHE, error_model="numpy", nogil=True)
def curvature_costs(lights: np.ndarray, boxes: np.ndarray, box_of: np.ndarray, light_of: np.ndarray,
                    specular: float, power: float, plane_y: float, eye: np.ndarray) -> np.ndarray:
    """curvature_cost for each pair (box_of[k], light_of[k])."""
    out = np.zeros(len(box_of))
    for k in range(len(box_of)):
        out[k] = curvature_cost(lights, light_of[k], boxes, box_of[k], specular, power, plane_y, eye)
    return out


@njit(cache=CACHE, error_model="numpy", nogil=True)
def highlight_ranges(lights: np.ndarray, boxes: np.ndarray, box_of: np.ndarray, light_of: np.ndarray,
                     specular: float, power: float, plane_y: float) -> tuple[np.ndarray, np.ndarray]:
    """highlight_range for each pair (box_of[k], light_of[k])."""
    low, high = np.zeros(len(box_of)), np.zeros(len(box_of))
    for k in range(len(box_of)):
        low[k], high[k] = highlight_range(lights, light_of[k], boxes, box_of[k], specular, power, plane_y)
    return low, high


@njit(cache=CACHE, error_model="numpy", inline="always")
def approximated(channel: float, low: float, high: float) -> tuple[float, float]:
    """(cost, value) of a term known to lie in [low, high] added at the middle instead: off by at most half the
    width, times the light's largest channel."""
    return channel * (high - low) * 0.5, (low + high) * 0.5


@njit(cache=CACHE, error_model="numpy", inline="always")
def cheapest_within(cost: np.ndarray, n: int, limit: float, scratch: np.ndarray, chosen: np.ndarray) -> float:
    """Marks chosen[i] for the cheapest of cost[:n] first while their sum stays within limit (of equal costs, the
    first ones); returns that sum. A quickselect finds the last cost taken and how many of its value: each round
    splits the undecided costs around a pivot and takes the cheaper part whole where it fits (no full sort)."""
    m = 0  # only what fits on its own can be chosen
    for i in range(n):
        if cost[i] <= limit:
            scratch[m] = cost[i]
            m += 1
    used, last, ties = 0.0, -1.0, 0  # the largest cost taken so far, and how many of it
    lo, hi = 0, m  # scratch[lo:hi]: costs above every one taken and below every one refused
    while lo < hi:
        a, b, c = scratch[lo], scratch[(lo + hi) // 2], scratch[hi - 1]
        pivot = max(min(a, b), min(max(a, b), c))  # the median of three
        less, i, more = lo, lo, hi  # three-way partition: [lo, less) < pivot, [less, more) == pivot
        while i < more:
            value = scratch[i]
            if value < pivot:
                scratch[i], scratch[less] = scratch[less], value
                less += 1
                i += 1
            elif value > pivot:
                more -= 1
                scratch[i], scratch[more] = scratch[more], value
            else:
                i += 1
        cheaper = 0.0
        for k in range(lo, less):
            cheaper += scratch[k]
        if used + cheaper > limit:
            hi = less  # the answer lies among the cheaper ones
            continue
        used += cheaper
        if less > lo:  # all the cheaper ones taken: the largest of them is the last so far
            last, ties = -1.0, 0
            for k in range(lo, less):
                if scratch[k] > last:
                    last, ties = scratch[k], 1
                elif scratch[k] == last:
                    ties += 1
        equal = 0
        while equal < more - less and used + pivot <= limit:
            used += pivot
            equal += 1
        if equal:
            last, ties = pivot, equal
        if equal < more - less:
            break  # the pivot does not fit again: nothing dearer does
        lo = more
    for i in range(n):
        chosen[i] = cost[i] < last or (cost[i] == last and ties > 0)
        if cost[i] == last and ties > 0:
            ties -= 1
    return used


@njit(cache=CACHE, error_model="numpy", nogil=True)
def leave_out(lights: np.ndarray, boxes: np.ndarray, parent_of: np.ndarray, parent_start: np.ndarray,
              parent_count: np.ndarray, parent_lights: np.ndarray, allowance: np.ndarray, held_back: float,
              specular: float, power: float, plane_y: float, approximate: bool, split: bool,
              bilinear: bool, eye: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per box c, of the lights its parent kept (parent_lights[parent_start[p]:][:parent_count[p]], p =
    parent_of[c]), leave out the cheapest first while their costs add up to at most allowance[c] less
    held_back; then, with split (and approximate), of the lights kept, leave out the highlight (their
    specular term) of the cheapest first while all the costs add up to at most allowance[c].

    A light skipped (approximate=False) costs its upper bound; approximated, it is added at the middle of its
    range and costs half the range's width; either way times its largest channel. So does a highlight left out.
    Returns (start, count, lights) of what each box keeps, in its parent's order except that the lights without
    their highlight come last, how many of each box's come without it, the cost spent per box, and per box the
    sum of what was approximated (RGB, and the colourless sum as the fourth value; zeros when skipping).
    bilinear (with approximate): a light may instead be added as the bilinear interpolation of its exact values
    at the box's corners (curvature_cost, where that is cheaper than the middle of its range): the seventh
    result, per box its 4 corners x 4 channels of those exact values (zeros without bilinear).
    """
    m = len(parent_of)
    start = np.empty(m, np.int64)
    total, widest = 0, 0
    for c in range(m):
        total += parent_count[parent_of[c]]
        widest = max(widest, parent_count[parent_of[c]])
    kept = np.empty(total, np.int64)  # room for every light weighed; each box's list follows the last one's
    written = 0
    count = np.zeros(m, np.int64)
    plain = np.zeros(m, np.int64)
    spent = np.zeros(m)
    far = np.zeros((m, 4))
    corners = np.zeros((m if bilinear else 0, 4, 4))
    exact = np.zeros(widest, np.bool_)  # bilinear: this light is added through its corners' exact values
    views = np.zeros((4, 5))  # bilinear: the box's corners and their directions towards the eye
    cost, middle, scratch = np.empty(widest), np.empty(widest), np.empty(widest)
    highlight_middle = np.empty(widest)
    kept_cost, at = np.empty(widest), np.empty(widest, np.int64)
    left_out, without, kept_without = np.empty(widest, np.bool_), np.zeros(widest, np.bool_), np.empty(widest, np.bool_)
    for c in range(m):
        first, n = parent_start[parent_of[c]], parent_count[parent_of[c]]
        # bilinear: a light whose constant costs at most this is added as a constant all the same (its corners
        # cost four evaluations for a saving of at most an eighth of the allowance, all such lights together)
        trivial = allowance[c] * SAFETY / (8.0 * max(n, 1))
        for i in range(n):
            j = parent_lights[first + i]
            if bilinear:
                low, high, curved = light_range_and_curvature(lights, j, boxes, c, specular, power, plane_y, eye,
                                                              trivial)
                cost[i], middle[i] = approximated(lights[j, LIGHT_CHANNEL], low, high)
                curved *= lights[j, LIGHT_CHANNEL]
                exact[i] = curved < cost[i] and cost[i] > trivial
                if exact[i]:
                    cost[i] = curved
                continue
            low, high = light_range(lights, j, boxes, c, specular, power, plane_y, approximate)
            if approximate:
                cost[i], middle[i] = approximated(lights[j, LIGHT_CHANNEL], low, high)
            else:
                cost[i] = lights[j, LIGHT_CHANNEL] * high
        limit = allowance[c] * SAFETY
        used = cheapest_within(cost, n, max(limit - held_back, 0.0), scratch, left_out)
        for i in range(n):
            without[i] = False
        if split and approximate:
            k = 0  # the highlights' ranges, of the lights kept only
            for i in range(n):
                if not left_out[i]:
                    j = parent_lights[first + i]
                    low, high = highlight_range(lights, j, boxes, c, specular, power, plane_y)
                    kept_cost[k], highlight_middle[i] = approximated(lights[j, LIGHT_CHANNEL], low, high)
                    at[k] = i
                    k += 1
            used += cheapest_within(kept_cost, k, limit - used, scratch, kept_without)
            for q in range(k):
                without[at[q]] = kept_without[q]
        if bilinear:
            corner_views(boxes, c, plane_y, eye, views)
        for i in range(n):
            if bilinear and left_out[i] and exact[i]:
                add_corners(lights, parent_lights[first + i], views, plane_y, specular, power, corners, c)
            elif approximate and (left_out[i] or without[i]):
                value = middle[i] if left_out[i] else highlight_middle[i]
                j = parent_lights[first + i]
                for channel in range(3):
                    far[c, channel] += value * lights[j, LIGHT_RED + channel]
                far[c, 3] += value
        spent[c] = used
        start[c] = written
        k = 0
        for i in range(n):
            if not left_out[i] and not without[i]:
                kept[start[c] + k] = parent_lights[first + i]
                k += 1
        for i in range(n):
            if without[i]:
                kept[start[c] + k] = parent_lights[first + i]
                k += 1
                plain[c] += 1
        count[c] = k
        written += k
    return start, count, kept[:written], plain, spent, far, corners


@njit(cache=CACHE, error_model="numpy", nogil=True)
def farthest_reach(lights: np.ndarray, boxes: np.ndarray, start: np.ndarray, count: np.ndarray,
                   kept: np.ndarray, n: int) -> np.ndarray:
    """Per light, the farthest distance from it to a box that keeps it (0 where none does): how far a light
    volume must reach."""
    reach = np.zeros(n)
    for c in range(len(start)):
        for i in range(start[c], start[c] + count[c]):
            j = kept[i]
            reach[j] = max(reach[j], _farthest(lights, j, boxes, c, lights[j, LIGHT_Y] - boxes[c, BOX_CY]))
    return reach


@njit(cache=CACHE, error_model="numpy", inline="always")
def _plane_box(corners: np.ndarray, plane_y: float, rect: np.ndarray, box: np.ndarray) -> bool:
    """The box around the points where a frustum's twelve edges (corners: 2 (y) x 2 (x) x 2 (near, far) x 3) meet
    the plane y = plane_y (and its corners on it), cut to rect (x0, z0, x1, z1), into box; False where it sees
    none of it."""
    low_x = low_z = np.inf
    high_x = high_z = -np.inf
    for a in range(2):
        for b in range(2):
            for k in range(2):
                # each edge once: from this corner along each index that is 0 here
                for axis in range(3):
                    if (a, b, k)[axis] == 1:
                        continue
                    a2, b2, k2 = a + (axis == 0), b + (axis == 1), k + (axis == 2)
                    hs = corners[a, b, k, 1] - plane_y
                    he = corners[a2, b2, k2, 1] - plane_y
                    for end, h in ((0, hs), (1, he)):  # a corner on the plane
                        if h == 0.0:
                            p = corners[a2, b2, k2] if end else corners[a, b, k]
                            low_x, high_x = min(low_x, p[0]), max(high_x, p[0])
                            low_z, high_z = min(low_z, p[2]), max(high_z, p[2])
                    if (hs <= 0.0) != (he <= 0.0):  # the edge crosses the plane
                        t = hs / (hs - he)
                        x = corners[a, b, k, 0] + t * (corners[a2, b2, k2, 0] - corners[a, b, k, 0])
                        z = corners[a, b, k, 2] + t * (corners[a2, b2, k2, 2] - corners[a, b, k, 2])
                        low_x, high_x = min(low_x, x), max(high_x, x)
                        low_z, high_z = min(low_z, z), max(high_z, z)
    x0, z0 = max(low_x, rect[0]), max(low_z, rect[1])
    x1, z1 = min(high_x, rect[2]), min(high_z, rect[3])
    if x0 <= x1 and z0 <= z1:
        box[0], box[1], box[2], box[3] = x0, z0, x1, z1
        return True
    return False


@njit(cache=CACHE, error_model="numpy", nogil=True)
def grid_plane_boxes(inverse: np.ndarray, x_ndc: np.ndarray, y_ndc: np.ndarray, plane_y: float,
                     rect: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per tile of a grid, _plane_box (zeros and False where it sees none of the plane), its frustum unprojected
    here (inverse: the view-projection's inverse; x_ndc: columns x 2 and y_ndc: rows x 2, each tile's edges in
    normalised device coordinates, on the near and far planes) without holding every corner at once. A tile whose
    corners are not all finite (float64 could not unproject them) is given all of rect."""
    rows, columns = len(y_ndc), len(x_ndc)
    box = np.zeros((rows, columns, 4))
    sees = np.zeros((rows, columns), np.bool_)
    corners = np.empty((2, 2, 2, 3))
    for r in range(rows):
        for c in range(columns):
            finite = True
            for a in range(2):
                for b in range(2):
                    for k in range(2):
                        x, y, z = x_ndc[c, b], y_ndc[r, a], -1.0 if k == 0 else 1.0
                        w = inverse[3, 0] * x + inverse[3, 1] * y + inverse[3, 2] * z + inverse[3, 3]
                        for i in range(3):
                            value = (inverse[i, 0] * x + inverse[i, 1] * y + inverse[i, 2] * z
                                     + inverse[i, 3]) / w
                            corners[a, b, k, i] = value
                            finite = finite and np.isfinite(value)
            if not finite:
                box[r, c, 0], box[r, c, 1], box[r, c, 2], box[r, c, 3] = rect[0], rect[1], rect[2], rect[3]
                sees[r, c] = True
            else:
                sees[r, c] = _plane_box(corners, plane_y, rect, box[r, c])
    return box, sees


@njit(cache=CACHE, error_model="numpy", nogil=True)
def lattice_bounds(light: np.ndarray, of_triangle: np.ndarray, steps: np.ndarray, weights: np.ndarray,
                   corners: np.ndarray, triples: np.ndarray, safety: float) -> np.ndarray:
    """The vertex mesh's check per drawn triangle (lighteditor.maths.adaptive_mesh.bounds_from_light gives the
    arrays' meaning): the largest gap between the light and its interpolation at the lattice points, plus
    safety x the largest second difference per unit length squared x (longest edge / order)^2 / 8. Its GPU copy,
    for the re-check, is shaders/lattice_bounds.fs (tests/test_mesh_check.py holds the two together)."""
    count, points = of_triangle.shape
    out = np.empty(count)
    for t in range(count):
        sampled = 0.0
        for q in range(points):
            row = of_triangle[t, q]
            for channel in range(3):
                interpolated = 0.0
                for v in range(3):
                    interpolated += weights[q, v] * light[of_triangle[t, corners[v]], channel]
                sampled = max(sampled, abs(light[row, channel] - interpolated))
        curvature = 0.0
        for m in range(triples.shape[0]):
            before, at = of_triangle[t, triples[m, 0]], of_triangle[t, triples[m, 1]]
            after = of_triangle[t, triples[m, 2]]
            for channel in range(3):
                second = abs(light[before, channel] - 2.0 * light[at, channel] + light[after, channel])
                curvature = max(curvature, second / steps[t, triples[m, 3]])
        out[t] = sampled + safety * curvature * steps[t, 3] / 8.0
    return out


numba_config.CACHE_DIR = _PREVIOUS_FOLDER  # every kernel above holds its cache's path already


def warm() -> None:
    """Compile (or load from numba's cache) every kernel once, on tiny inputs: scripts/setup runs this so that a
    first render or the editor's first culled frame does not wait for the compiler (several seconds, once)."""
    lights, boxes = np.zeros((1, LIGHT_COLUMNS)), np.zeros((1, BOX_COLUMNS))
    index = np.zeros(1, np.int64)
    cone_sines(np.ones(1), np.ones(1))
    for approximate in (False, True):
        pair_ranges(lights, boxes, index, index, 0.5, 16.0, 0.0, approximate)
        leave_out(lights, boxes, index, index, np.ones(1, np.int64), index, np.ones(1), 0.0, 0.5, 16.0,
                  0.0, approximate, approximate, approximate, np.ones(3))
    highlight_ranges(lights, boxes, index, index, 0.5, 16.0, 0.0)
    farthest_reach(lights, boxes, index, np.ones(1, np.int64), index, 1)
    grid_plane_boxes(np.eye(4), np.zeros((1, 2)), np.zeros((1, 2)), 0.0, np.zeros(4))
    lattice_bounds(np.zeros((3, 3)), np.zeros((1, 3), np.int64), np.ones((1, 4)), np.eye(3), np.arange(3),
                   np.array([[0, 1, 2, 0]]), 1.0)
