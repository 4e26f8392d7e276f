"""The FMU binary's loader (native/pyfmu.c runs it, from the FMU's resources/): imports the FMU's
entry module resources/<name>.py under a name unique to its source (whose text names the
content-hashed package, build.package_name), so two builds of one block in a process never share
code, and instances of one build share one copy.  resources/ is on sys.path only while the module
runs for the first time: each instance unpacked in a folder of its own would otherwise add an
entry for good.  Returns the slave class."""


def load(resources, name):
    import hashlib
    import importlib.util
    import os
    import sys

    path = os.path.join(resources, name + '.py')
    with open(path, 'rb') as f:
        digest = hashlib.sha1(f.read()).hexdigest()[:16]
    key = '_pyfmu_%s_%s' % (name, digest)
    mod = sys.modules.get(key)
    if mod is None:
        spec = importlib.util.spec_from_file_location(key, path)
        mod = importlib.util.module_from_spec(spec)
        sys.path.insert(0, resources)
        try:
            spec.loader.exec_module(mod)
        finally:
            if resources in sys.path:
                sys.path.remove(resources)
        sys.modules[key] = mod
    return getattr(mod, name)
