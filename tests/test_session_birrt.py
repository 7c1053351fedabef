"""Sessions with the bidirectional IRRT: guided, recorded, replayed to the same trees."""

from hpp_irrt import InteractiveSession, SessionRecord, make_device, replay
from hpp_irrt.planners import BiIRRT, BiIRRTOptions


def test_a_bidirectional_session_replays_exactly(hole, tmp_path):
    device = make_device("simulated", hole, dexterity="medium", seed=0)
    result = InteractiveSession(hole, device, BiIRRTOptions(), seed=0).run(time_limit=30.0)
    assert isinstance(result.planner, BiIRRT) and result.solution.solved
    assert len(result.solution.trees) == 2 and result.planner.events
    file = result.record.save(tmp_path / "session.json")
    record = SessionRecord.load(file)
    assert record.planner == "birrt"
    solution, planner, same = replay(record, hole)
    assert same and isinstance(planner, BiIRRT) and solution.solved
