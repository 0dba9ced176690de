// `focal convert IN OUT.nrrd`: loads any input the loader accepts (with its corrections: de-shear,
// resampling, padding -> air, NaN policy) and writes it as gzip NRRD with ITK (io::writeNrrd).
// METHOD §0: the geometry written is the loaded Volume's (LPS mm); voxels keep their type.
#include <cstdio>
#include <string>

#include "app/cli/cli_common.h"
#include "app/cli/command_options.h"

namespace focal::cli {

int runConvert(const ConvertOptions& o) {
    io::LoadOptions options;
    options.seriesUid = o.series;
    options.strict = o.strict;
    options.progress = terminalProgress();
    VolumePtr v = io::loadVolume(o.input, options);
    for (const std::string& w : v->info().warnings) {
        std::fprintf(stderr, "focal: warning: %s\n", w.c_str());
    }
    printReaderWarnings(stderr, *v, o.verbose, "focal: warning: ");
    io::writeNrrd(*v, o.output);
    const ivec3 d = v->dims();
    std::printf("wrote %s: %d x %d x %d, %s\n", o.output.c_str(), d.x, d.y, d.z,
                v->voxelType() == VoxelType::Int16 ? "int16" : "float32");
    return 0;
}

}  // namespace focal::cli
