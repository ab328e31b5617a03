//! A controller step allocates nothing: generated and interpreted, counted by
//! a global allocator in this dedicated test binary. Only allocations of the
//! thread that is counting are counted (libtest's own thread may allocate
//! at any time).
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use fsmc_codegen::Interpreted;
use fsmc_runtime::{Controller, Reference, State};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

mod fsmc {
    fsmc_macros::controller!("../specs/aerosonde_fsmc.fsmc");
}
mod smc {
    fsmc_macros::controller!("../specs/aerosonde_smc.fsmc");
}
mod smc_tanh {
    fsmc_macros::controller!("../specs/aerosonde_smc_tanh.fsmc");
}
mod fsmc_thesis {
    fsmc_macros::controller!("../specs/aerosonde_fsmc_thesis.fsmc");
}
mod compensated {
    fsmc_macros::controller!("ui/specs/compensated.fsmc");
}

fn inputs() -> Vec<(State, Reference, f64)> {
    let mut v = Vec::new();
    for k in 0..200 {
        let t = k as f64 * 0.01;
        let x = State {
            pn: 20.0 * t,
            pd: -100.0 + t.sin(),
            u: 19.7,
            w: 3.4,
            phi: 0.3 * t.sin(),
            theta: 0.17,
            psi: 0.2 * t,
            p: 0.1,
            q: -0.05,
            r: 0.2,
            va: 20.0,
            alpha: 0.17,
            ..State::default()
        };
        let r = Reference {
            position: [20.0 * t + 5.0, 3.0, -100.0],
            velocity: [20.0, 0.0, 0.0],
            ..Reference::default()
        };
        let dt = if k % 50 == 49 { f64::NAN } else { 0.01 };
        v.push((x, r, dt));
    }
    v
}

fn count(c: &mut dyn Controller, inputs: &[(State, Reference, f64)]) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut sink = 0.0;
    for (x, r, dt) in inputs {
        sink += std::hint::black_box(c.step(x, r, *dt)).thrust;
    }
    std::hint::black_box(sink);
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn steps_do_not_allocate() {
    COUNTING.with(|c| c.set(true));
    let inputs = inputs();
    let root = fsmc_tests::repo_root();
    let mut gens: Vec<(&str, Box<dyn Controller>)> = vec![
        ("aerosonde_fsmc", Box::new(fsmc::AerosondeFsmc::new())),
        ("aerosonde_smc", Box::new(smc::AerosondeSmc::new())),
        (
            "aerosonde_smc_tanh",
            Box::new(smc_tanh::AerosondeSmcTanh::new()),
        ),
        (
            "aerosonde_fsmc_thesis",
            Box::new(fsmc_thesis::AerosondeFsmcThesis::new()),
        ),
        (
            "../tests/ui/specs/compensated",
            Box::new(compensated::CompensatedVariant::new()),
        ),
    ];
    for (stem, g) in gens.iter_mut() {
        let m = fsmc_codegen::load_spec_at(&root, &format!("specs/{stem}.fsmc")).unwrap();
        let mut interp = Interpreted::new(&m).unwrap();
        assert_eq!(
            count(g.as_mut(), &inputs),
            0,
            "{stem}: generated step allocated"
        );
        assert_eq!(
            count(&mut interp, &inputs),
            0,
            "{stem}: interpreted step allocated"
        );
        // The counter works at all:
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        std::hint::black_box(vec![1u8; 16]);
        assert!(ALLOCATIONS.load(Ordering::SeqCst) > before);
    }
}
