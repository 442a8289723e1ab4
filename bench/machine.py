"""What the Python benchmarks record of the machine (bench/machine.h is the C++ benchmarks')."""


def cpu_model():
    """The processor's model name from /proc/cpuinfo, or "unknown"."""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"
