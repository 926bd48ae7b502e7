"""Every test: no warm-up of the library arms at an app's start (app/web/warmup.py; its own
tests turn it on), so that apps started by tests derive only what each test asks for."""

import os

os.environ.setdefault("TERMSCOPE_WARM_LIBRARY", "0")
