"""The control loop tying the admittance law to the simulated arm."""
