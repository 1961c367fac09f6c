"""Prints where a prefix's Python looks for packages, relative to the prefix: Debian's rule for
/usr (lib/python3/dist-packages) and /usr/local (lib/python3.X/dist-packages), else the standard
lib/python3.X/site-packages (a venv, /opt/...). Run by `cmake --install` with the prefix it
installs into."""
import os
import sys
import sysconfig

prefix = os.path.normpath(sys.argv[1])
schemes = sysconfig.get_scheme_names()
if prefix == "/usr" and "deb_system" in schemes:
    path = sysconfig.get_path("platlib", "deb_system", vars={"base": prefix, "platbase": prefix})
elif prefix == "/usr/local" and "posix_local" in schemes:
    path = sysconfig.get_path("platlib", "posix_local", vars={"base": "/usr", "platbase": "/usr"})
else:
    path = sysconfig.get_path("platlib", "posix_prefix", vars={"base": prefix, "platbase": prefix})
print(os.path.relpath(path, prefix))
