"""One swing and many: the modal system, the protocol, the integrators, the loop's runtime (compiled), simulate(), results, batches, the exact engine."""
