/* Test plugin in plain C99: a field that absorbs particles below `level`
 * (entry port "impact"), drains at `drain_rate` kg/s, and can send the
 * water back out as particles through exit port "splash". */
#include <fountain/plugin.h>

#include <stdio.h>
#include <stdlib.h>

typedef struct pool {
    const ftn_host *host;
    double level, drain_rate, splash_mass;
    double held, drained;
} pool;

static const ftn_param_desc params[] = {
    {sizeof(ftn_param_desc), "level", FTN_TYPE_NUMBER, "0", "m", "absorb below this height", 0, 0, 0, 0, 0},
    {sizeof(ftn_param_desc), "drain_rate", FTN_TYPE_NUMBER, "0", "kg/s", "drained per second", 1, 0, 1e9, 0, 0},
    {sizeof(ftn_param_desc), "splash_mass", FTN_TYPE_NUMBER, "0", "kg", "mass of one splash per step", 1, 0, 1e9, 0, 0},
};

static const ftn_port_desc ports[] = {
    {sizeof(ftn_port_desc), "impact", FTN_PORT_ENTRY, "test_ballistic", "particles below level"},
    {sizeof(ftn_port_desc), "splash", FTN_PORT_EXIT, "", "water thrown back up"},
};

static ftn_status pool_create(const ftn_host *host, const ftn_create_info *info, void **instance, char *err,
                              size_t err_size) {
    pool *p = (pool *)calloc(1, sizeof(pool));
    (void)info;
    if (!p) {
        snprintf(err, err_size, "out of memory");
        return FTN_OUT_OF_MEMORY;
    }
    p->host = host;
    host->config_number(host->ctx, "level", &p->level);
    host->config_number(host->ctx, "drain_rate", &p->drain_rate);
    host->config_number(host->ctx, "splash_mass", &p->splash_mass);
    *instance = p;
    return FTN_OK;
}

static void pool_destroy(void *instance) { free(instance); }

static ftn_status pool_step(void *instance, const ftn_step_info *info, ftn_particles *particles, char *err,
                            size_t err_size) {
    pool *p = (pool *)instance;
    double d = p->drain_rate * info->dt;
    (void)particles;
    (void)err;
    (void)err_size;
    if (d > p->held) d = p->held;
    p->held -= d;
    p->drained += d;
    if (p->splash_mass > 0 && p->held >= p->splash_mass) {
        double pos[3] = {0, 0, p->level + 1.0}, vel[3] = {0, 0, 1.0}, m = p->splash_mass;
        if (p->host->spawn(p->host->ctx, 1, 1, pos, vel, &m) == FTN_OK) p->held -= m;
    }
    return FTN_OK;
}

static ftn_status pool_claim(void *instance, const ftn_claim_info *info, ftn_particles *c, uint32_t *claims,
                             size_t *claimed, char *err, size_t err_size) {
    pool *p = (pool *)instance;
    size_t n = 0, i;
    (void)info;
    (void)err;
    (void)err_size;
    for (i = 0; i < c->count; ++i)
        if (c->position[3 * i + 2] < p->level) {
            claims[i] = 1;
            p->held += c->mass[i];
            ++n;
        }
    *claimed = n;
    return FTN_OK;
}

static ftn_status pool_mass(void *instance, ftn_field_mass *out) {
    pool *p = (pool *)instance;
    out->held = p->held;
    out->drained = p->drained;
    return FTN_OK;
}

static const ftn_module_desc pool_desc = {
    sizeof(ftn_module_desc), "org.fountain.test.pool", "test_pool", {0, 1, 0},
    "test: absorbing field", FTN_MODULE_FIELD, 0,
    params, 3, NULL, 0, ports, 2,
    pool_create, pool_destroy, pool_step, NULL, pool_claim, pool_mass, NULL,
    NULL, NULL, /* no save_state: a simulation with it cannot be saved */
    NULL};      /* no capabilities declared */

static const ftn_module_desc *const modules[] = {&pool_desc};

FTN_EXPORT const ftn_plugin_entry fountain_plugin_entry = {
    sizeof(ftn_plugin_entry), {FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH}, "fountain-test-pool", {0, 1, 0}, 1, modules};
