//! The entry of the four-pair kernels (`kinematics_lanes`, `kinematics_lanes_2d`,
//! `update_lanes`, `plastic_split_lanes`): the AVX2 kernel where the processor has it.

/// Returns `$kernel($args)`, an AVX2 kernel that returns how many pairs it covered, when
/// the processor has AVX2; else evaluates to 0 (the caller's one-pair loop does all the
/// pairs). Other architectures always get 0.
macro_rules! avx2_kernel {
    ($kernel:path; $($arg:expr),+ $(,)?) => {{
        #[cfg(target_arch = "x86_64")]
        if $crate::solver::lanes::has_avx2() {
            // SAFETY: the processor has AVX2, the only feature the kernel needs.
            return unsafe { $kernel($($arg),+) };
        }
        let _ = ($($arg,)+);
        0
    }};
}
pub(super) use avx2_kernel;
