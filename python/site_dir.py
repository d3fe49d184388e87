# Prints the interpreter's platlib (where compiled packages go), relative to
# the prefix it lies below (/usr/local for Debian's posix_local scheme, else
# sys.prefix), so that cmake --install honours CMAKE_INSTALL_PREFIX; prints it
# absolute when it is below neither.
import os
import sys
import sysconfig

platlib = sysconfig.get_paths()["platlib"]
for base in ("/usr/local", sys.prefix, sys.base_prefix):
    base = base.rstrip("/")
    if platlib.startswith(base + "/"):
        print(os.path.relpath(platlib, base))
        break
else:
    print(platlib)
