#!/usr/bin/env bash
# End-to-end test of `kart render`: a short race run becomes an MP4 with the expected
# number of frames (ffprobe) and PNG frames that are images; a run that lacks a file or a
# column, and bad settings, exit 2 naming what is wrong.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

expect 0 "race: indoor180" -- "$kart" race --track "$root/tracks/indoor180.csv" --laps 1 --out "$work/run"
for file in track.csv reference.csv kart.yaml race_config.yaml; do
  [ -s "$work/run/$file" ] || fail "the run lacks $file"
done
head -1 "$work/run/horizon.csv" | grep -qx "t,node,x,y,left_x,left_y,right_x,right_y" || fail "horizon header"

# 1 s at 10 fps from t = 8 s: frames at 8.0, 8.1, ..., 9.0.
expect 0 "render: 11 frames \(160x90, chase\)" -- "$kart" render --run "$work/run" --out "$work/lap.mp4" \
  --start 8 --duration 1 --fps 10 --width 160 --height 90
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames \
  -of csv=p=0 "$work/lap.mp4")
[ "$frames" = "11" ] || fail "the video has $frames frames, not 11"
size=$(ffprobe -v error -select_streams v:0 -show_entries stream=width,height -of csv=p=0 "$work/lap.mp4")
[ "$size" = "160,90" ] || fail "the video is $size, not 160,90"
[ ! -e "$work/lap.mp4.tmp.mp4" ] || fail "the temporary video was left behind"

expect 0 "render: 3 frames \(64x48, top\)" -- "$kart" render --run "$work/run" --frames "$work/png" \
  --camera top --start 5 --duration 0.2 --fps 10 --width 64 --height 48
[ "$(ls "$work/png" | grep -c '^frame_0000[0-2].png$')" = "3" ] || fail "PNG frames: $(ls "$work/png")"
file "$work/png/frame_00000.png" | grep -q "PNG image data, 64 x 48" || fail "not a 64x48 PNG"

# Bad input: exit 2, one line naming the file and the column or the option.
cp -r "$work/run" "$work/old"
sed -i '1s/.*/t,node,x,y/' "$work/old/horizon.csv"
sed -i 's/^\([^,]*,[^,]*,[^,]*,[^,]*\),.*/\1/' "$work/old/horizon.csv"
expect 2 "horizon.csv.*left_x" -- "$kart" render --run "$work/old" --out "$work/x.mp4"
rm "$work/old/track.csv"
expect 2 "track.csv.*missing" -- "$kart" render --run "$work/old" --out "$work/x.mp4"
expect 2 "camera" -- "$kart" render --run "$work/run" --out "$work/x.mp4" --camera side
expect 2 "width.*even" -- "$kart" render --run "$work/run" --out "$work/x.mp4" --width 161
expect 2 "out" -- "$kart" render --run "$work/run"
[ ! -e "$work/x.mp4" ] || fail "a failed render left a video"

finish cli_render_command
