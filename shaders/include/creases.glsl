// Where a vertex goes so that the triangles' edges follow the crystal's ridges and valleys: the
// nearest crease or crease junction of its facet within a snap radius. A function of the
// position alone, so every patch that shares a vertex moves it alike (no cracks).
// Mirrored once in Rust by `src/core/creases.rs`.
//
// In noise coordinates (x = sphere point * cell density, so x lies on the sphere of radius
// k = cell density), the facet of the nearest site m and its nearest bisector (towards q1) is
// the region where every f(y) = c - dot(y, g) >= 0, y measured from the vertex:
// - the valley, the bisector itself: g = n1, c = d1 (the edge distance);
// - a ridge with each other bisector j: g = nj - n1, c = dj - d1.
// (n the bisectors' unit normals pointing away from m, d their distances.) Each crease is the
// circle where its plane cuts the sphere; two creases meet where the planes' line pierces it.
// The facet's edge distance d1 - dot(y, n1) is exact on its creases, so a snapped vertex lies on
// the exact surface too.
#ifndef CREASES_GLSL
#define CREASES_GLSL

// One bounding plane of a facet, relative to the vertex: f(y) = c - dot(y, g).
struct Bound {
    vec3 g;
    float c;
    float dist;  // c over the tangential part of g: how far along the sphere the crease is
};

// The nearest point to x of the circle where c - dot(y, g) = 0 cuts the sphere |x + y| = k;
// false if the plane misses the sphere.
bool crease_point(vec3 x, float k, Bound b, out vec3 y) {
    float gg = dot(b.g, b.g);
    // The plane in absolute coordinates: dot(X, g) = C.
    float C = b.c + dot(x, b.g);
    vec3 center = (C / gg) * b.g;
    float r2 = k * k - C * C / gg;
    vec3 foot = x + (b.c / gg) * b.g;  // x projected onto the plane
    vec3 out_of_center = foot - center;
    float len2 = dot(out_of_center, out_of_center);
    if (r2 <= 0.0 || len2 <= 1e-20) {
        y = vec3(0.0);
        return false;
    }
    y = center + out_of_center * (sqrt(r2) * inversesqrt(len2)) - x;
    return true;
}

// The nearest point to x where the creases of a and b meet on the sphere |x + y| = k; false
// where the planes are (nearly) parallel or their line misses the sphere.
bool crease_junction(vec3 x, float k, Bound a, Bound b, out vec3 y) {
    y = vec3(0.0);
    float aa = dot(a.g, a.g);
    float ab = dot(a.g, b.g);
    float bb = dot(b.g, b.g);
    float det = aa * bb - ab * ab;
    if (det <= 1e-6 * aa * bb) {
        return false;
    }
    // The line's point in the planes' span, then along their cross product onto the sphere.
    vec3 y0 = ((a.c * bb - b.c * ab) / det) * a.g + ((b.c * aa - a.c * ab) / det) * b.g;
    vec3 t = cross(a.g, b.g);
    float tt = dot(t, t);
    vec3 p = x + y0;
    float pt = dot(p, t);
    float disc = pt * pt - tt * (dot(p, p) - k * k);
    if (disc < 0.0) {
        return false;
    }
    float root = sqrt(disc);
    float nearest = -dot(y0, t) / tt;
    float s1 = (-pt - root) / tt;
    float s2 = (-pt + root) / tt;
    y = y0 + (abs(s1 - nearest) < abs(s2 - nearest) ? s1 : s2) * t;
    return true;
}

// Keeps the two bounds nearest along the sphere (a nearer than b).
void keep_nearest(inout Bound a, inout Bound b, vec3 g, float c, vec3 u) {
    vec3 tangential = g - dot(g, u) * u;
    float len2 = dot(tangential, tangential);
    if (len2 <= 1e-12) {
        return;
    }
    float dist = c * inversesqrt(len2);
    if (dist < a.dist) {
        b = a;
        a = Bound(g, c, dist);
    } else if (dist < b.dist) {
        b = Bound(g, c, dist);
    }
}

#endif
