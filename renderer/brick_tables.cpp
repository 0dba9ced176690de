// BrickTableCache storage (METHOD §7): lookups by value equality of the key or of the visibility
// table, least recently used replaced first. Choices: the distances are computed outside the lock,
// so a frame waits on another only for a lookup, never for a computation.
#include "renderer/brick_tables.h"

namespace focal {

BrickTableCache::BrickTableCache(const BrickTableCache& other) {
    *this = other;
}

BrickTableCache& BrickTableCache::operator=(const BrickTableCache& other) {
    if (this == &other) {
        return *this;
    }
    std::scoped_lock lock(m_mutex, other.m_mutex);
    m_entries = other.m_entries;
    m_nextEntry = other.m_nextEntry;
    m_distances = other.m_distances;
    m_nextDistances = other.m_nextDistances;
    return *this;
}

std::optional<BrickTables> BrickTableCache::find(const BrickTablesKey& key) {
    std::lock_guard<std::mutex> lock(m_mutex);
    for (std::size_t i = 0; i < m_entries.size(); ++i) {
        if (m_entries[i] && m_entries[i]->key == key) {
            m_nextEntry = 1 - i;
            return m_entries[i]->tables;
        }
    }
    return std::nullopt;
}

void BrickTableCache::store(const BrickTablesKey& key, const BrickTables& tables) {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_entries[m_nextEntry] = Entry{key, tables};
    m_nextEntry = 1 - m_nextEntry;
}

std::shared_ptr<const std::vector<std::uint8_t>> BrickTableCache::skipDistances(
    const BrickGrid& grid, const std::vector<std::uint8_t>& visible) {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        for (std::size_t i = 0; i < m_distances.size(); ++i) {
            const Distances& d = m_distances[i];
            if (d.distances != nullptr && d.counts == grid.brickCounts() && d.visible == visible) {
                m_nextDistances = 1 - i;
                return d.distances;
            }
        }
    }
    auto distances =
        std::make_shared<const std::vector<std::uint8_t>>(brickSkipDistances(grid, visible));
    std::lock_guard<std::mutex> lock(m_mutex);
    m_distances[m_nextDistances] = Distances{grid.brickCounts(), visible, distances};
    m_nextDistances = 1 - m_nextDistances;
    return distances;
}

void BrickTableCache::clear() {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_entries = {};
    m_distances = {};
    m_nextEntry = 0;
    m_nextDistances = 0;
}

}  // namespace focal
