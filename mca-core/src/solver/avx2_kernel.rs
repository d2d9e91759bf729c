//! The entry of the four-pair kernels (`kinematics_lanes`, `kinematics_lanes_2d`,
//! `update_lanes`, `plastic_split_lanes`): the AVX2 kernel where the processor has it,
//! and the same kernel compiled for AVX-512VL where the processor has that.
//!
//! The AVX-512VL build runs the same four-lane code: the same IEEE operations in the same
//! order (no fused multiply-add, no approximate reciprocals), so the same bits. What it
//! gains is 32 vector registers instead of 16: the 3D kinematics keeps more of its
//! intermediate vectors in registers instead of on the stack (`solver::tests_threads`
//! checks the bits against the AVX2 build).

/// Returns `$wide($args)` when `$allow_wide` and the processor has AVX-512F and
/// AVX-512VL, else `$kernel($args)` when it has AVX2: kernels that return how many pairs
/// they covered. Else evaluates to 0 (the caller's one-pair loop does all the pairs).
/// Other architectures always get 0.
macro_rules! avx2_kernel {
    ($kernel:path, $wide:path, $allow_wide:expr; $($arg:expr),+ $(,)?) => {{
        #[cfg(target_arch = "x86_64")]
        {
            if $allow_wide && $crate::solver::lanes::has_avx512vl() {
                // SAFETY: the processor has AVX2, AVX-512F and AVX-512VL, the features
                // of the wide kernel.
                return unsafe { $wide($($arg),+) };
            }
            if $crate::solver::lanes::has_avx2() {
                // SAFETY: the processor has AVX2, the only feature the kernel needs.
                return unsafe { $kernel($($arg),+) };
            }
        }
        let _ = ($allow_wide, $($arg,)+);
        0
    }};
}
pub(super) use avx2_kernel;

/// Defines the two builds of a kernel module's entry, `run` with AVX2 and `run_wide` with
/// AVX-512VL, both calling the `#[inline(always)]` function `$body` with the arguments
/// (so each build compiles the whole loop for its features).
macro_rules! two_builds {
    ($(<$($g:ident: $bound:path),+>)? ($($arg:ident: $ty:ty),+ $(,)?) => $body:ident) => {
        /// The groups of four pairs, with AVX2 (no fused multiply-add: Rust never
        /// contracts).
        #[target_feature(enable = "avx2")]
        pub(super) fn run$(<$($g: $bound),+>)?($($arg: $ty),+) -> usize {
            $body$(::<$($g),+>)?($($arg),+)
        }

        /// [`run`] compiled for AVX-512VL: 32 vector registers, the same operations and
        /// bits.
        #[target_feature(enable = "avx2,avx512f,avx512vl")]
        pub(super) fn run_wide$(<$($g: $bound),+>)?($($arg: $ty),+) -> usize {
            $body$(::<$($g),+>)?($($arg),+)
        }
    };
}
pub(super) use two_builds;
