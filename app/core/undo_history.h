// UndoHistory<T>: undo/redo of parameter edits as whole-value snapshots of T.
// A change is committed once input settles (no widget active), so one slider drag is one step.
// T needs no operator==: the caller says when it changed (panels return "changed"). Bounded.
#pragma once

#include <cstddef>
#include <deque>
#include <utility>

namespace focal::app {

template <typename T>
class UndoHistory {
public:
    explicit UndoHistory(std::size_t limit = 256) : m_limit(limit) {}

    // Forget all history; `current` becomes the committed state.
    void reset(const T& current) {
        m_undo.clear();
        m_redo.clear();
        m_committed = current;
        m_pending = false;
    }

    // Call once per frame; `changed`: the live state was edited this frame; `settled`: no widget
    // is active. Once an edit has settled, the state before it becomes an undo step. Returns true
    // when a step was recorded.
    bool update(const T& live, bool changed, bool settled) {
        m_pending = m_pending || changed;
        if (!m_pending || !settled) {
            return false;
        }
        m_pending = false;
        push(m_undo, std::move(m_committed));
        m_redo.clear();
        m_committed = live;
        return true;
    }

    bool canUndo() const { return m_pending || !m_undo.empty(); }
    bool canRedo() const { return !m_pending && !m_redo.empty(); }
    std::size_t undoDepth() const { return m_undo.size(); }
    std::size_t redoDepth() const { return m_redo.size(); }

    // Restores the previous state into `live`. An edit still in progress is committed first, so
    // undo returns to the state before it.
    bool undo(T& live) {
        update(live, false, true);
        if (m_undo.empty()) {
            return false;
        }
        push(m_redo, std::move(m_committed));
        m_committed = std::move(m_undo.back());
        m_undo.pop_back();
        live = m_committed;
        return true;
    }

    // Re-applies the step undone last; refused after a new edit (that edit dropped the redo
    // branch).
    bool redo(T& live) {
        if (m_pending || m_redo.empty()) {
            return false;
        }
        push(m_undo, std::move(m_committed));
        m_committed = std::move(m_redo.back());
        m_redo.pop_back();
        live = m_committed;
        return true;
    }

private:
    void push(std::deque<T>& stack, T&& value) {
        stack.push_back(std::move(value));
        while (stack.size() > m_limit) {
            stack.pop_front();
        }
    }

    std::size_t m_limit;
    std::deque<T> m_undo;
    std::deque<T> m_redo;
    T m_committed{};
    bool m_pending = false;
};

}  // namespace focal::app
