// sio-world: procedural towns, training datasets and rendered aerial tiles of HD maps.
#include <exception>
#include <iostream>

#include "commands.h"

int main(int argc, char** argv) {
    CLI::App app{"sio-world: the synthetic world (aerial renderer, procedural towns, simulated OSM)"};
    app.require_subcommand(1);
    sio_world::add_render(app);
    sio_world::add_town(app);
    sio_world::add_osm_prior(app);
    sio_world::add_osm_offsets(app);
    sio_world::add_dataset(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) { return app.exit(e); } catch (const std::exception& e) {
        std::cerr << "sio-world: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
