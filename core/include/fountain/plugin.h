/* Fountain plugin ABI.
 *
 * A plugin is a shared library exporting one symbol, `fountain_plugin_entry`
 * (see FTN_ENTRY_SYMBOL), a const ftn_plugin_entry. Everything that crosses
 * the boundary is plain C99: no exception, no C++ type, no allocation that
 * the other side must free.
 *
 * Versioning. The host refuses a plugin whose abi.major differs from
 * FTN_ABI_MAJOR or whose abi.minor is newer than the host's. Every struct
 * starts with `struct_size`; a reader copies min(struct_size, sizeof) into a
 * zeroed struct, so fields appended in a later minor read as zero.
 *
 * Particles. The host owns all particle storage. A particle module declares
 * its extra channels; the host allocates them next to the standard channels
 * (position, velocity, mass, id, position_prev) and hands the module views
 * (ftn_particles) for the duration of one call. A view is valid only until
 * that call returns: the host may grow, compact or move storage in between.
 * Particle order is no one's promise: the host's removals fill holes with
 * the last particles, and during step, before it sets any fate, a module
 * may permute its own particles (every channel of the view, the standard
 * ones and the extra ones, by one permutation, so each particle keeps all
 * its values and its id). The host keeps nothing by index across a step;
 * what it does in store order after the step (exits, claims, mass sums) it
 * does in the order the step left. A module whose results must not depend
 * on the order does not sum floats in it.
 *
 * Errors. Callbacks return ftn_status and may write a NUL-terminated message
 * into the caller-supplied buffer `err` of `err_size` bytes.
 *
 * Threads. The host calls a module from one thread at a time; a module may
 * parallelise inside its callbacks (TBB is what the built-in modules use),
 * but must give results that do not depend on the thread count.
 */
#ifndef FOUNTAIN_PLUGIN_H
#define FOUNTAIN_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FTN_ABI_MAJOR 1
#define FTN_ABI_MINOR 3
#define FTN_ABI_PATCH 0

#define FTN_ENTRY_SYMBOL "fountain_plugin_entry"

#if defined(_WIN32)
#define FTN_EXPORT __declspec(dllexport)
#else
#define FTN_EXPORT __attribute__((visibility("default")))
#endif

/* An index that names nothing (no neighbour triangle, no port). */
#define FTN_NONE 0xFFFFFFFFu

typedef struct ftn_version {
    uint32_t major;
    uint32_t minor;
    uint32_t patch;
} ftn_version;

typedef enum ftn_status {
    FTN_OK = 0,
    FTN_ERROR = 1,            /* generic failure, see err */
    FTN_INVALID_ARGUMENT = 2, /* bad parameter value or call */
    FTN_OUT_OF_MEMORY = 3,
    FTN_NOT_FOUND = 4,        /* no such key, geometry, capability */
    FTN_NOT_CONNECTED = 5,    /* spawn into a port no transition uses */
    FTN_UNSUPPORTED = 6
} ftn_status;

typedef enum ftn_log_level {
    FTN_LOG_DEBUG = 0,
    FTN_LOG_INFO = 1,
    FTN_LOG_WARNING = 2,
    FTN_LOG_ERROR = 3
} ftn_log_level;

/* ------------------------------------------------------------------ */
/* Parameter schema                                                    */
/* ------------------------------------------------------------------ */

/* Types a parameter accepts: a bit mask, so `ground` can take a number or a
 * geometry name. */
typedef enum ftn_value_type {
    FTN_TYPE_NUMBER = 1u << 0,  /* any real number */
    FTN_TYPE_INTEGER = 1u << 1, /* a whole number (also accepted where NUMBER is) */
    FTN_TYPE_BOOL = 1u << 2,
    FTN_TYPE_STRING = 1u << 3,
    FTN_TYPE_LIST = 1u << 4,
    FTN_TYPE_MAP = 1u << 5
} ftn_value_type;

/* One entry of a module's parameter schema.
 *
 * `path` names the key inside the module's scene mapping. Nested keys use
 * dots ("roughness.amplitude"); the elements of a list use "[]"
 * ("origin[]", "colliders[].restitution"). A MAP or LIST entry must exist
 * for every parent of a nested path. The host rejects any scene key that
 * has no schema entry, any value whose type is not in `types`, any number
 * outside [min, max] (when has_range), and any list whose length differs
 * from `length` (when length > 0).
 *
 * `default_yaml` is the default in YAML flow syntax ("0.5", "[0, 0]",
 * "none"), or NULL for a required key. The host merges defaults into the
 * configuration before create(), so a module can read every key that has a
 * default. */
typedef struct ftn_param_desc {
    uint32_t struct_size;
    const char *path;
    uint32_t types;           /* ftn_value_type mask */
    const char *default_yaml; /* NULL: required (unless an optional group) */
    const char *unit;         /* SI unit, "" when none */
    const char *doc;
    uint32_t has_range;
    double min;
    double max;
    uint32_t length;          /* for LIST: exact length, 0 = any */
    uint32_t optional;        /* 1: may be absent even without a default */
} ftn_param_desc;

/* ------------------------------------------------------------------ */
/* Particle channels                                                   */
/* ------------------------------------------------------------------ */

typedef enum ftn_scalar {
    FTN_F32 = 1,
    FTN_F64 = 2,
    FTN_U32 = 3,
    FTN_I32 = 4,
    FTN_U64 = 5
} ftn_scalar;

/* Bytes of one component of scalar type `scalar`; 0 for an unknown type.
 * The host and the modules size channels with it (one rule for both). */
static inline uint32_t ftn_scalar_size(uint32_t scalar) {
    switch (scalar) {
        case FTN_F32: case FTN_U32: case FTN_I32: return 4;
        case FTN_F64: case FTN_U64: return 8;
        default: return 0;
    }
}

/* An extra channel a particle module keeps per particle ("triangle",
 * "uv", "age"). New particles get `default_value` in every component. */
typedef struct ftn_channel_desc {
    uint32_t struct_size;
    const char *name;
    uint32_t scalar;     /* ftn_scalar */
    uint32_t components; /* 1..4 */
    double default_value;
    const char *doc;
} ftn_channel_desc;

/* A view of `count` particles. Standard channels are float64 xyz
 * interleaved (position[3*i+k]); mass is float64; id is uint64, unique in
 * the whole simulation and stable across transitions.
 *
 * `fate` (step only) is zeroed by the host before the call; the module sets
 * it to say where a particle goes after the step:
 *   0                     stays in this module
 *   FTN_FATE_PORT(k)      leaves through exit port k (index into ports[])
 *   FTN_FATE_DRAINED      removed by a sink (counted as drained)
 *   FTN_FATE_CULLED       left the scene bounds or its lifetime (culled)
 * and must count how many it set in `*fate_count`.
 *
 * `position_prev` holds the position at the start of the most recent step;
 * entry transitions test the segment position_prev -> position. A module
 * whose descriptor has FTN_MODULE_WRITES_PREV writes it itself during step
 * (cheaper: no extra pass); otherwise the host copies it before step.
 *
 * `channels[j]` points at extra channel j of the descriptor, laid out
 * count * components scalars of its type. */
typedef struct ftn_particles {
    uint32_t struct_size;
    size_t count;
    double *position;
    double *velocity;
    double *mass;
    uint64_t *id;
    double *position_prev;
    uint32_t *fate;
    size_t *fate_count;
    void *const *channels;
    uint32_t channel_count;
} ftn_particles;

#define FTN_FATE_STAY 0u
#define FTN_FATE_PORT(k) ((uint32_t)(k) + 1u)
#define FTN_FATE_DRAINED 0xFFFFFFF0u
#define FTN_FATE_CULLED 0xFFFFFFF1u

/* ------------------------------------------------------------------ */
/* Ports: where water leaves or enters a module                         */
/* ------------------------------------------------------------------ */

typedef enum ftn_port_kind {
    /* The module decides: particles with FTN_FATE_PORT(k), or water a field
     * hands to host->spawn(), go to the module this port is wired to. */
    FTN_PORT_EXIT = 1,
    /* The module decides what it takes from another module: the host calls
     * claim() with the source's particles after every step. */
    FTN_PORT_ENTRY = 2
} ftn_port_kind;

typedef struct ftn_port_desc {
    uint32_t struct_size;
    const char *name;          /* "detach", "impact", "splash", ... */
    uint32_t kind;             /* ftn_port_kind */
    /* What is wired by default when the scene lists no transitions, comma
     * separated: capability ids ("fountain.drops/1"), matched against the
     * `capabilities` a module type declares, or module type names
     * ("spray"). NULL or "": none. */
    const char *default_peers;
    const char *doc;
} ftn_port_desc;

/* ------------------------------------------------------------------ */
/* Geometry the host loads for every module                             */
/* ------------------------------------------------------------------ */

/* A welded triangle mesh in world space, with adjacency. Edge e of
 * triangle t runs from triangles[3t+e] to triangles[3t+(e+1)%3] (edge 0 =
 * AB, 1 = BC, 2 = CA). neighbors[3t+e] is the triangle across it or
 * FTN_NONE for an open or non-manifold edge; neighbor_edges[3t+e] is the
 * index of the same edge in that neighbour. Valid for the simulation's
 * whole lifetime. */
typedef struct ftn_mesh {
    uint32_t struct_size;
    const char *name;
    uint32_t vertex_count;
    const double *vertices;      /* 3 * vertex_count */
    uint32_t triangle_count;
    const uint32_t *triangles;   /* 3 * triangle_count */
    const uint32_t *neighbors;   /* 3 * triangle_count */
    const uint8_t *neighbor_edges; /* 3 * triangle_count */
    const double *normals;       /* 3 * triangle_count, unit, from winding */
    double bounds_min[3];
    double bounds_max[3];
    /* Collision material from the scene's geometry entry. */
    double restitution;
    double friction;
    uint32_t sink; /* 1: whatever hits it is drained */
} ftn_mesh;

/* ------------------------------------------------------------------ */
/* The host: services a module may call                                 */
/* ------------------------------------------------------------------ */

typedef struct ftn_host {
    uint32_t struct_size;
    ftn_version abi;
    void *ctx; /* pass back as the first argument of every call below */

    void (*log)(void *ctx, uint32_t level, const char *message);

    /* Configuration: the module's scene mapping merged with its defaults.
     * Paths as in ftn_param_desc, with list indices: "colliders[1].name".
     * Returned strings stay valid for the simulation's lifetime.
     * config_type returns the ftn_value_type of the value, 0 if absent. */
    uint32_t (*config_type)(void *ctx, const char *path);
    ftn_status (*config_number)(void *ctx, const char *path, double *out);
    ftn_status (*config_bool)(void *ctx, const char *path, int *out);
    ftn_status (*config_string)(void *ctx, const char *path, const char **out);
    ftn_status (*config_length)(void *ctx, const char *path, size_t *out);
    /* "file:line:column" of a key, for error messages ("" if unknown). */
    const char *(*config_location)(void *ctx, const char *path);

    /* Scene geometry, by name or by index. */
    uint32_t (*geometry_count)(void *ctx);
    ftn_status (*geometry_at)(void *ctx, uint32_t index, ftn_mesh *out);
    ftn_status (*geometry)(void *ctx, const char *name, ftn_mesh *out);

    /* Fields: hand new particles to the module wired to exit port `port`.
     * The host copies the arrays (3n, 3n, n doubles) before returning.
     * FTN_NOT_CONNECTED if the port is not wired: keep the water then.
     * FTN_OUT_OF_MEMORY if the stores and this step's hand-overs would
     * hold more particles than the machine's memory: fail the step. */
    ftn_status (*spawn)(void *ctx, uint32_t port, size_t n,
                        const double *position, const double *velocity,
                        const double *mass);
    /* 1 if a transition uses the port (exit or entry). */
    int (*port_connected)(void *ctx, uint32_t port);
} ftn_host;

/* ------------------------------------------------------------------ */
/* Calls into a module                                                  */
/* ------------------------------------------------------------------ */

/* The scene's wind (simulation.wind, ABI 1.2): a steady velocity and gusts
 * (RMS speed, wavelength, mean period; 0 amplitude: none). fountain/wind.h
 * evaluates the field at a point and time from this and the seed. */
typedef struct ftn_wind {
    double velocity[3];    /* m/s */
    double gust_amplitude; /* m/s */
    double gust_scale;     /* m */
    double gust_period;    /* s */
} ftn_wind;

typedef struct ftn_create_info {
    uint32_t struct_size;
    const char *instance_name; /* the scene's name for this module */
    double dt;                 /* fixed step, s */
    double gravity[3];         /* m/s^2 */
    double bounds_min[3];      /* scene bounds, m */
    double bounds_max[3];
    uint64_t seed;
    const char *scene_dir;     /* folder of the scene file */
    /* Names of geometries owned (their `geometry` parameter) by modules this
     * one hands water to. Through the target's entry ports (e.g. the
     * surface module's mesh for spray): do not collide with them, the
     * target claims what crosses them. Through this module's exit ports
     * (e.g. a pool overflowing onto the film's mesh): where the water goes. */
    const char *const *handover_geometries;
    uint32_t handover_geometry_count;
    ftn_wind wind; /* ABI 1.2; zero from an older host: still air */
} ftn_create_info;

typedef struct ftn_step_info {
    uint32_t struct_size;
    double dt;
    double time;        /* at the start of the step, s */
    uint64_t step;      /* index of this step, from 0 */
    uint64_t seed;
    double gravity[3];
    double bounds_min[3];
    double bounds_max[3];
    /* FTN_STEP_* bits, for this module (appended: check struct_size). */
    uint32_t flags;
} ftn_step_info;

/* The host (a script through its views, an embedding program) may have
 * written this module's particle arrays since the module's last step:
 * positions and position_prev, velocities or channels. A module that keeps
 * something valid only while its own steps alone move the particles (a
 * drop known to be at rest because it has not moved) checks it again. */
#define FTN_STEP_PARTICLES_EDITED 0x1u

/* Nothing reads what this module hands out through its capabilities (the
 * fields, e.g. a film's velocity) after this step: the host steps on
 * before anyone looks (a step inside an output frame, with no script hooks
 * or script emitters). A module may leave out work that only such a read
 * needs; what its own steps use stays the same. */
#define FTN_STEP_UNREAD 0x2u

typedef enum ftn_insert_origin {
    FTN_INSERT_EMITTER = 1,  /* from a scene emitter */
    FTN_INSERT_TRANSFER = 2, /* from another module, through a transition */
    FTN_INSERT_SCRIPT = 3    /* from the Python API's emit() */
} ftn_insert_origin;

/* New particles were appended at [first, first + count) of the view:
 * position, velocity, mass, id are set, extra channels hold their
 * defaults. `tags` (one per new particle, or NULL) carries what the
 * module's own claim() wrote for each, e.g. the hit triangle. */
typedef struct ftn_insert_info {
    uint32_t struct_size;
    uint32_t origin;          /* ftn_insert_origin */
    const char *source;       /* instance name of the source module, or emitter name */
    const uint32_t *tags;
    double time;
} ftn_insert_info;

/* An entry test: `candidates` are the source's particles after its step
 * (read position_prev -> position for the segment). For every particle
 * the module takes it sets claims[i] to a non-zero tag (passed back to
 * insert()) and counts them in *claimed. It may rewrite the position and
 * velocity of a claimed particle: the rewritten values are what it
 * receives. A field module absorbs what it claims right here. */
typedef struct ftn_claim_info {
    uint32_t struct_size;
    uint32_t port;            /* index of the entry port */
    const char *source;       /* instance name of the source module */
    const char *source_type;  /* its module type */
    double dt;
    double time;
} ftn_claim_info;

typedef enum ftn_module_kind {
    FTN_MODULE_PARTICLES = 1, /* the host keeps particles for it */
    FTN_MODULE_FIELD = 2      /* a grid or other state of its own */
} ftn_module_kind;

typedef enum ftn_module_flags {
    FTN_MODULE_WRITES_PREV = 1u << 0
} ftn_module_flags;

/* The mass a field module holds and has drained (kg), for the ledger. */
typedef struct ftn_field_mass {
    uint32_t struct_size;
    double held;    /* now, absolute */
    double drained; /* cumulative since create */
} ftn_field_mass;

/* Where save_state writes its bytes (ABI 1.1). */
typedef struct ftn_state_writer {
    uint32_t struct_size;
    void *ctx;
    void (*write)(void *ctx, const void *data, size_t size);
} ftn_state_writer;

typedef struct ftn_module_desc {
    uint32_t struct_size;
    const char *id;          /* reverse domain, "org.fountain.surface" */
    const char *type;        /* scene type name, "surface" */
    ftn_version version;
    const char *doc;
    uint32_t kind;           /* ftn_module_kind */
    uint32_t flags;          /* ftn_module_flags */

    const ftn_param_desc *params;
    uint32_t param_count;
    const ftn_channel_desc *channels; /* particle modules only */
    uint32_t channel_count;
    const ftn_port_desc *ports;
    uint32_t port_count;

    ftn_status (*create)(const ftn_host *host, const ftn_create_info *info,
                         void **instance, char *err, size_t err_size);
    void (*destroy)(void *instance);

    /* Advance by info->dt. `particles` is NULL for a field module. */
    ftn_status (*step)(void *instance, const ftn_step_info *info,
                       ftn_particles *particles, char *err, size_t err_size);

    /* Particle modules: initialise new particles (may be NULL). */
    ftn_status (*insert)(void *instance, const ftn_insert_info *info,
                         ftn_particles *particles, size_t first, size_t count,
                         char *err, size_t err_size);

    /* Entry ports: decide which candidates to take (may be NULL). */
    ftn_status (*claim)(void *instance, const ftn_claim_info *info,
                        ftn_particles *candidates, uint32_t *claims,
                        size_t *claimed, char *err, size_t err_size);

    /* Field modules: the mass they hold (may be NULL for particle modules). */
    ftn_status (*field_mass)(void *instance, ftn_field_mass *out);

    /* Optional capabilities by id with revision ("fountain.heightfield/1");
     * returns a table whose layout that id defines, or NULL. */
    const void *(*get_capability)(void *instance, const char *id);

    /* ABI 1.1, for restarts: the module's own state besides the particles
     * the host keeps (a field's grid, a wet map, counters). save_state
     * writes it with writer->write (any number of calls, between steps);
     * load_state gets exactly those bytes back, on an instance just created
     * from the same scene, and must reject bytes it cannot use. A module
     * with no state of its own writes nothing. NULL (or a plugin built
     * against ABI 1.0): the host refuses to save a simulation with it. */
    ftn_status (*save_state)(void *instance, const ftn_state_writer *writer, char *err, size_t err_size);
    ftn_status (*load_state)(void *instance, const void *data, size_t size, char *err, size_t err_size);

    /* ABI 1.3: the capability ids its instances answer in get_capability,
     * comma separated ("fountain.drops/1"), for what must be known before
     * any instance exists: default wiring (ftn_port_desc::default_peers).
     * NULL (or a plugin built against an older ABI): none declared. */
    const char *capabilities;
} ftn_module_desc;

typedef struct ftn_plugin_entry {
    uint32_t struct_size;
    ftn_version abi;           /* FTN_ABI_MAJOR/MINOR/PATCH it was built with */
    const char *name;          /* "fountain-surface" */
    ftn_version version;       /* the plugin's own version */
    uint32_t module_count;
    const ftn_module_desc *const *modules;
} ftn_plugin_entry;

#ifdef __cplusplus
} /* extern "C" */
#endif

/* Capabilities (get_capability), one header each: the pool's heightfield,
 * the film's wet map, the film's thickness, the drops. Included here so
 * that plugins written before they moved still compile. */
#include "fountain/ext/drops.h"
#include "fountain/ext/film.h"
#include "fountain/ext/heightfield.h"
#include "fountain/ext/wetmap.h"

#endif /* FOUNTAIN_PLUGIN_H */
