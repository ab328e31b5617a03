//! Bare-metal PIL image of one generated controller (written by `fsmc pil`,
//! docs/pil.md): the step behind a C-ABI shim over flat arrays, since the
//! runtime's types are not `#[repr(C)]`. No startup code: the runner loads
//! the segments, points SP at `_stack_top` and calls the shims.
#![no_std]
#![no_main]

/// The generated controller's float type (`fsmc pil --precision`).
type F = {{FLOAT}};
{{TYPES}}

include!("controller.rs");

/// Inputs and output of one step, for the runner: state (15), reference
/// (10), command (14, `held` is the step's return value).
#[no_mangle]
static mut FSMC_PIL_IO: [F; 40] = [0.0; 40];

static mut CONTROLLER: {{CONTROLLER}} = {{CONTROLLER}}::new();

/// Forgets the controller's memory, as after `new()`.
#[no_mangle]
pub extern "C" fn fsmc_pil_reset() {
    // SAFETY: the runner is the only caller and calls one shim at a time.
    unsafe { *core::ptr::addr_of_mut!(CONTROLLER) = {{CONTROLLER}}::new() }
}

/// One control step: `state[15]`, `reference[10]` in, `command[14]` out
/// (thrust, δa, δe, δr, δt, surfaces[6], attitude reference[3]); returns
/// `held`.
///
/// # Safety
/// The pointers must be valid for their lengths and not overlap.
#[no_mangle]
pub unsafe extern "C" fn fsmc_pil_step(
    state: *const F,
    reference: *const F,
    dt: F,
    command: *mut F,
) -> bool {
    let x = &*(state as *const [F; 15]);
    let r = &*(reference as *const [F; 10]);
    let state = State {
        pn: x[0], pe: x[1], pd: x[2], u: x[3], v: x[4], w: x[5],
        phi: x[6], theta: x[7], psi: x[8], p: x[9], q: x[10], r: x[11],
        va: x[12], alpha: x[13], beta: x[14],
    };
    let reference = Reference {
        position: [r[0], r[1], r[2]],
        velocity: [r[3], r[4], r[5]],
        acceleration: [r[6], r[7], r[8]],
        roll: r[9],
    };
    let c = (*core::ptr::addr_of_mut!(CONTROLLER)).step(&state, &reference, dt);
    let out = &mut *(command as *mut [F; 14]);
    *out = [
        c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t,
        c.surfaces[0], c.surfaces[1], c.surfaces[2], c.surfaces[3], c.surfaces[4], c.surfaces[5],
        c.attitude_reference[0], c.attitude_reference[1], c.attitude_reference[2],
    ];
    c.held
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
