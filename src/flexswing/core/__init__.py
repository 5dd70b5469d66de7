"""The physics: what is swung (specs, torque), the shaft's modes, the compiled equations of motion (kernels), validity ranges, kinematics. SI units, no I/O."""
