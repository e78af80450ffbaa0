// The crystal's lighting: Lambert + ambient sky, Phong specular with a Fresnel weight,
// and Henyey-Greenstein scattering in Schlick's form.
#ifndef LIGHTING_GLSL
#define LIGHTING_GLSL

#define PI 3.14159265358979

struct Material {
    vec3 albedo;
    vec3 specular_color;
    float specular_strength; // 0: no highlights (the report's Figure 3, left), 1: the original
    float specular_power;
    float translucency; // the phase function's g
    float edge;         // Voronoi edge distance, cell units
};

struct Light {
    vec3 dir;     // unit vector towards the light
    vec3 color;
    vec3 ambient;
};

// Schlick's approximation of the Henyey-Greenstein phase function. g is clamped so k <= 1.
float schlick_phase(float g, float cos_theta) {
    float gc = min(g, 0.9381);
    float k = 1.55 * gc - 0.55 * gc * gc * gc;
    float denom = 1.0 - k * cos_theta;
    return (1.0 - k * k) / (4.0 * PI * denom * denom);
}

// N: unit normal out of the surface; V: unit vector towards the viewer. Everything comes from
// three dot products (the fragment stage's cost matters on a CPU renderer):
// - the half vector H = normalize(L + V) gives H.V = sqrt((1 + L.V) / 2);
// - R = reflect(-L, N) gives R.V = 2 (N.L)(N.V) - L.V.
vec3 shade_crystal(Material m, Light l, vec3 N, vec3 V) {
    float n_dot_l = dot(N, l.dir);
    float n_dot_v = dot(N, V);
    float l_dot_v = dot(l.dir, V);
    vec3 diffuse = m.albedo * (max(n_dot_l, 0.0) * l.color + l.ambient);

    float f = 1.0 - sqrt(max(0.5 + 0.5 * l_dot_v, 0.0));
    float f2 = f * f;
    float fresnel = f2 * f2 * f; // (1 - H.V)^5
    float r_dot_v = max(2.0 * n_dot_l * n_dot_v - l_dot_v, 0.0);
    vec3 specular = m.specular_strength * l.color * mix(m.specular_color, vec3(1.0), fresnel)
        * pow(r_dot_v, m.specular_power);

    float cos_theta = -l_dot_v; // dot(-V, L)
    vec3 scatter = schlick_phase(m.translucency, cos_theta) * m.edge * m.albedo * l.color;

    return diffuse + specular + scatter;
}

#endif
