#include <cstdio>
#include "urbantrench/extract/layers.hpp"
int main(int argc, char **argv) {
    ut::extract::LayerOptions o;
    if (argc == 2)
        o.osm_path = argv[1];
    else {
        o.roads_path = argv[1];
        o.buildings_path = argv[2];
    }
    try {
        auto d = ut::extract::read_layers(o);
        std::printf("epsg %d buildings %zu roads %zu merged %ld default %.2f\n", d.frame.epsg(),
                    d.buildings.size(), d.roads.size(), d.pieces_merged, d.default_height_m);
        int src[5] = {0, 0, 0, 0, 0};
        for (auto &b : d.buildings) src[static_cast<int>(b.height_source)]++;
        for (int i = 0; i < 5; ++i)
            std::printf("%s %d\n", ut::extract::height_source_name(static_cast<ut::extract::HeightSource>(i)),
                        src[i]);
        for (auto &w : d.warnings) std::printf("warn %s: %ld\n", w.first.c_str(), w.second);
    } catch (std::exception &e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
