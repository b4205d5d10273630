// SPDX-License-Identifier: MIT OR Apache-2.0
//
// A Flamenco 3 job type for inkgraph: one `exec` command per chunk of frames, each an
// `inkgraph render` of that chunk that keeps frames already written (--no-overwrite),
// so a task that fails and is re-queued renders only what is missing. Copy it into the
// Manager's `scripts/` folder. Written from Flamenco's documentation of custom job
// types and its `exec` command; not run here (see README.md).

const JOB_TYPE = {
    label: "inkgraph",
    settings: [
        { key: "graph", type: "string", subtype: "file_path", required: true,
          description: "The look: an inkgraph graph file (.ron)" },
        { key: "model", type: "string", subtype: "file_path", required: true,
          description: "The model (.glb, .gltf, .obj)" },
        { key: "frames", type: "string", required: true, default: "1-48",
          description: "Frames to render, e.g. '1-48' or '1-10,20-30'" },
        { key: "chunk_size", type: "int32", default: 12,
          description: "Frames one task renders" },
        { key: "turn_frames", type: "int32", default: 48,
          description: "The turntable's length in frames (the job's length)" },
        { key: "size", type: "string", default: "512x512",
          description: "Image size, WIDTHxHEIGHT" },
        { key: "output", type: "string", subtype: "file_path", required: true,
          description: "Output template, e.g. /render/shot/f_####.png" },
        { key: "job_dir", type: "string", subtype: "dir_path", required: true,
          description: "Folder for the chunks' manifests" },
    ],
};

// The words after `inkgraph` in each chunk's command; {name} is the job setting of
// that name, {frames} the chunk. src/main.rs's tests parse these words with inkgraph's
// own command line parser.
const COMMAND = [
    "render", "{graph}",
    "--model", "{model}",
    "--size", "{size}",
    "--frames", "{frames}",
    "--turn-frames", "{turn_frames}",
    "-o", "{output}",
    "--no-overwrite",
    "--manifest", "{job_dir}/manifest_{frames}.json",
];

// A chunk as inkgraph reads it: Flamenco's chunker writes a one-frame chunk as "7",
// which inkgraph would read as a count (frames 1-7), so it becomes "7-7".
function chunkFrames(chunk) {
    return /^\d+$/.test(chunk) ? `${chunk}-${chunk}` : chunk;
}

function commandArgs(settings, frames) {
    const values = Object.assign({}, settings, { frames: frames });
    return COMMAND.map((word) =>
        word.replace(/\{(\w+)\}/g, (field, key) => (key in values ? String(values[key]) : field)));
}

function compileJob(job) {
    const settings = job.settings;
    for (const chunk of frameChunker(settings.frames, settings.chunk_size)) {
        const frames = chunkFrames(chunk);
        const task = author.Task(`render-${frames}`, "misc");
        task.addCommand(author.Command("exec", {
            exe: "inkgraph",
            args: commandArgs(settings, frames),
        }));
        job.addTask(task);
    }
}
