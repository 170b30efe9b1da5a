/*
 * embed.c -- a program that embeds libvtm through <vtm/vtm.h> alone.
 *
 * It loads a coolant loop from text, sweeps the pump speed without reading
 * the model again, and prints for each speed the flow, the jacket
 * temperature after 600 s and the pump's shaft work. An output callback
 * records the jacket temperature every 60 s of the first run.
 *
 *   usage: embed [MODEL.yaml]     (without an argument: the built-in loop)
 * Exit status 0 on success, 1 on any libvtm error (printed).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <vtm/vtm.h>

static const char *loop =
    "vtm: 1\n"
    "name: embedded_loop\n"
    "media:\n"
    "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
    "components:\n"
    "  tank:   {type: volume, medium: coolant, V: \"2 L\", T0: \"25 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: \"25 degC\", heat: \"20 kW\"}\n"
    "  pump:   {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9}\n"
    "  back:   {type: resistance, from: jacket, to: tank, c2: 8.0e9}\n"
    "  amb:    {type: fixed_temperature, T: \"25 degC\"}\n"
    "  rad:    {type: conductor, a: tank, b: amb, G: \"800 W/K\"}\n"
    "simulation: {start: 0, stop: 600, rtol: 1e-7, atol: 1e-7}\n";

typedef struct record {
    int n;
    double t[32], T[32];
} record;

static int on_output(void *user, double t, const double *v, int n)
{
    record *r = user;
    if (r->n < 32) {
        r->t[r->n] = t;
        r->T[r->n] = v[0];
        r->n++;
    }
    return 0; /* keep going */
}

static int fail(vtm_ctx *ctx)
{
    fprintf(stderr, "embed: %s\n", vtm_errmsg(ctx));
    return 1;
}

int main(int argc, char **argv)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *model = NULL;
    if (!ctx)
        return 1;
    vtm_status st = argc > 1 ? vtm_model_load_file(ctx, argv[1], &model)
                             : vtm_model_load_string(ctx, loop, "embedded_loop", NULL, &model);
    if (st)
        return fail(ctx);
    printf("libvtm %s, model stops at %g s\n", vtm_version(), vtm_model_stop(model));
    printf("speed [rad/s],m_flow [kg/s],jacket.T [degC],pump work [kJ]\n");
    const double speeds[] = {150, 300, 450};
    for (int k = 0; k < 3; k++) {
        vtm_sim *sim = NULL;
        record rec = {0};
        if (vtm_model_set_param(model, "pump.speed", speeds[k]) || vtm_sim_new(model, &sim))
            return fail(ctx);
        int jacket = vtm_sim_var_index(sim, "jacket.T");
        int flow = vtm_sim_var_index(sim, "pump.m_flow");
        if (jacket < 0 || flow < 0)
            return fail(ctx);
        if (k == 0 && vtm_sim_set_output(sim, 60.0, &jacket, 1, on_output, &rec))
            return fail(ctx);
        if (vtm_sim_run(sim, vtm_model_stop(model)))
            return fail(ctx);
        double work = 0;
        for (int i = 0; i < vtm_sim_energy_count(sim); i++) {
            const char *comp, *kind;
            double joules;
            vtm_sim_energy_row(sim, i, &comp, &kind, &joules);
            if (!strcmp(comp, "pump") && !strcmp(kind, "work_in"))
                work = joules;
        }
        printf("%g,%.6g,%.6g,%.6g\n", speeds[k], vtm_sim_var_value(sim, flow),
               vtm_sim_var_value(sim, jacket) - 273.15, work / 1e3);
        if (k == 0) {
            printf("# jacket.T every 60 s at %g rad/s:", speeds[k]);
            for (int i = 0; i < rec.n; i++)
                printf(" %.2f", rec.T[i] - 273.15);
            printf("\n");
        }
        vtm_sim_free(sim);
    }
    vtm_model_free(model);
    vtm_ctx_free(ctx);
    return 0;
}
