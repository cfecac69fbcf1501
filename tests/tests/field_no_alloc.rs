//! `VelocityField::eval_batch` never allocates (counting global allocator, thread-local
//! counter, so the parallel test runner does not disturb the count).

use flowmppi_core::Vec2;
use flowmppi_core::prior::{Field, Scratch, VelocityField};
use flowmppi_host::train::testing::{blob_of, random_net, small_mlp, small_transformer};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

fn allocs() -> usize {
    ALLOCS.with(|c| c.get())
}

#[test]
fn eval_does_not_allocate() {
    for arch in [small_mlp(), small_transformer()] {
        let (vm, _) = random_net(&arch, 1).unwrap();
        for int8 in [false, true] {
            let bytes = blob_of(&arch, &vm, int8).unwrap();
            let z = vec![Vec2::new(0.1, 0.02); 13 * 80];
            let mut out = vec![Vec2::zeros(); 13 * 80];
            let mut scratch: Box<Scratch<40_000>> = Box::default();
            let before = allocs();
            let f = Field::from_blob(&bytes).unwrap();
            assert!(f.scratch_len(80) <= 40_000);
            for (len, tau) in [(80, 0.0), (80, 0.5), (33, 0.9), (1, 1.0)] {
                f.eval_batch(&z[..13 * len], len, Vec2::new(0.6, 0.1), tau, &mut out[..13 * len], &mut scratch.buf)
                    .unwrap();
            }
            assert_eq!(allocs() - before, 0, "loading or evaluating allocated");
        }
    }
    // The counter works.
    let before = allocs();
    let v = std::hint::black_box(vec![1u8; 10]);
    drop(v);
    assert!(allocs() > before);
}
