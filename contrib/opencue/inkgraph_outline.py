"""An OpenCue outline for an inkgraph frame job: one Shell layer whose frames are
dispatched in chunks, each an `inkgraph render` of its chunk that keeps frames already
written (--no-overwrite), so a retried frame renders only what is missing.

    python3 inkgraph_outline.py GRAPH MODEL OUT JOB_DIR [FRAMES] [CHUNK]

Written from OpenCue's pyoutline documentation; not run here (see README.md).
"""

import sys

from outline import Outline, cuerun
from outline.modules.shell import Shell

# The command of each chunk; RQD replaces #FRAME_START# and #FRAME_END# with the
# chunk's first and last frame, {name} is filled in below. src/main.rs's tests parse
# these words with inkgraph's own command line parser.
COMMAND = [
    "inkgraph", "render", "{graph}",
    "--model", "{model}",
    "--size", "{size}",
    "--frames", "#FRAME_START#-#FRAME_END#",
    "--turn-frames", "{frames}",
    "-o", "{out}",
    "--no-overwrite",
    "--manifest", "{job_dir}/manifest_#FRAME_START#.json",
]


def main(graph, model, out, job_dir, frames="48", chunk="12", size="512x512"):
    settings = dict(graph=graph, model=model, out=out, job_dir=job_dir,
                    frames=frames, size=size)
    command = [word.format(**settings) for word in COMMAND]
    job = Outline("inkgraph")
    job.add_layer(Shell("render", command=command, range="1-%s" % frames,
                        chunk=int(chunk)))
    cuerun.launch(job, use_pycuerun=False)


if __name__ == "__main__":
    main(*sys.argv[1:])
