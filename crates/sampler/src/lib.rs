//! slosh-sampler (in progress).
