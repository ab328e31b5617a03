/*
 * A small C program flying the shipped lift FSMC from its generated C
 * (examples/c/README.md): level flight north at 20 m/s, 30 m up, tracking
 * a reference 2 m to the east and 1 m higher; a few 100 Hz steps with the
 * aircraft moved on by its own velocity, then one step with a NaN roll
 * angle, which the controller answers with its last good command (held).
 */
#include <stdio.h>

#include "aerosonde_fsmc.h"

static void print_command(int k, const fsmc_command *u)
{
    printf("step %d: thrust %8.4f N  delta_a %+.5f  delta_e %+.5f  delta_r %+.5f rad  "
           "delta_t %.4f  theta_d %+.5f rad%s\n",
           k, u->thrust, u->delta_a, u->delta_e, u->delta_r, u->delta_t,
           u->attitude_reference[1], u->held ? "  (held)" : "");
}

int main(void)
{
    AerosondeFsmc controller; /* no malloc: the memory is this struct */
    aerosonde_fsmc_init(&controller);
    fsmc_state x = {
        .pn = 0.0, .pe = 0.0, .pd = -30.0, .u = 20.0, .v = 0.0, .w = 0.9,
        .phi = 0.0, .theta = 0.045, .psi = 0.0, .p = 0.0, .q = 0.0, .r = 0.0,
        .va = 20.0, .alpha = 0.045, .beta = 0.0,
    };
    const double dt = 0.01;
    for (int k = 0; k < 5; k++) {
        fsmc_reference ref = {
            .position = { 20.0 * dt * (k + 1), 2.0, -31.0 },
            .velocity = { 20.0, 0.0, 0.0 },
            .acceleration = { 0.0, 0.0, 0.0 },
            .roll = 0.0,
        };
        fsmc_command u = aerosonde_fsmc_step(&controller, &x, &ref, dt);
        print_command(k, &u);
        x.pn += 20.0 * dt;
    }
    /* A sensor glitch: the step holds the last good command. */
    fsmc_state glitch = x;
    glitch.phi = 0.0 / 0.0;
    fsmc_reference ref = { { x.pn, 2.0, -31.0 }, { 20.0, 0.0, 0.0 }, { 0.0, 0.0, 0.0 }, 0.0 };
    fsmc_command u = aerosonde_fsmc_step(&controller, &glitch, &ref, dt);
    print_command(5, &u);
    return u.held ? 0 : 1;
}
