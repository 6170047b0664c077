// eulerlab template (Go): a program that speaks eulerlab's line protocol on stdin/stdout.
//
// It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
// Fill in compose and decompose in the first marked region below and, if you have them, the
// quaternion functions in the second (optional); everything else is the protocol.
//
//	build:  go build -o eulerlab-adapter .
//	check:  eulerlab check exec:'./eulerlab-adapter' --seq {{SEQ}}
//
// Protocol (one request line in, one response line out, flushed):
//
//	compose <seq> <n> a11 a12 a13 a21 ...     n rows of 3 angles
//	decompose <seq> <n> r11 r12 ... r33 ...   n rows of 9 entries, row-major
//	from_quaternion <seq> <n> q1 q2 q3 q4 ... n rows of 4 components, in quaternionLayout
//	to_quaternion <seq> <n> a11 a12 a13 ...   n rows of 3 angles
//	-> ok <n> <row> <row> ...                 a row: its numbers, or one token "!message"
//
// Numbers are shortest round-trip decimals, or NaN, Infinity, -Infinity.
//
// Return an error (refuse("...")) to refuse a row (bad input: NaN, a reflection, ...): eulerlab
// counts a refusal as the right answer to bad input (a ValueError) and as a failure on valid input.
// A panic is a bug: it ends the program, which eulerlab reports as a crash on that row.
package main

import (
	"bufio"
	"errors"
	"fmt"
	"io"
	"math"
	"os"
	"strconv"
	"strings"
)

// Angles are the three angles of the sequence, in argument order (radians).
type Angles = [3]float64

// Matrix is a rotation matrix, row-major: r[3*i+j] is R_ij.
type Matrix = [9]float64

// Quaternion is a quaternion's 4 components, in the order quaternionLayout names.
type Quaternion = [4]float64

// refuse makes the error that refuses a row with this message.
func refuse(message string) error {
	return errors.New(message)
}

// ==== eulerlab: your implementation below ====
// compose: 3 angles of {{SEQ}} in argument order (radians) -> R, row-major.
// decompose: R, row-major -> 3 angles (canonical box: {{RANGES}}).
func compose(a Angles) (Matrix, error) {
	return Matrix{}, refuse("not implemented")
}

func decompose(r Matrix) (Angles, error) {
	return Angles{}, refuse("not implemented")
}

// ==== eulerlab: end of your implementation ====

// ==== eulerlab: your quaternion functions below (optional) ====
// fromQuaternion: q, 4 components in quaternionLayout -> 3 angles (canonical box as for decompose).
// toQuaternion: 3 angles of {{SEQ}} (radians) -> q, 4 components in quaternionLayout (either sign).
// Hamilton quaternions (v -> q v q*); a q that is not unit stands for q / |q|.
// Offer them by naming their component order: quaternionLayout = "wxyz" (w first) or "xyzw" (w last);
// "" offers neither. With quaternion functions only, set matrices = false (compose and decompose are
// then not offered; a program with only quaternion functions is a complete target).
const quaternionLayout = ""
const matrices = true

func fromQuaternion(q Quaternion) (Angles, error) {
	return Angles{}, refuse("not implemented")
}

func toQuaternion(a Angles) (Quaternion, error) {
	return Quaternion{}, refuse("not implemented")
}

// ==== eulerlab: end of your quaternion functions ====

const seqImplemented = "{{SEQ}}"

// op is one request kind the program answers.
type op struct {
	name   string
	perRow int // the number of values in a row; 0: one per axis of the request's sequence
	fn     func(values []float64) ([]float64, error)
}

// offered lists the request kinds, in the hello's order.
func offered() []op {
	var ops []op
	if matrices {
		ops = append(ops,
			op{"compose", 0, func(v []float64) ([]float64, error) {
				var a Angles
				copy(a[:], v)
				r, err := compose(a)
				return r[:], err
			}},
			op{"decompose", 9, func(v []float64) ([]float64, error) {
				var r Matrix
				copy(r[:], v)
				a, err := decompose(r)
				return a[:], err
			}})
	}
	if quaternionLayout != "" {
		ops = append(ops,
			op{"from_quaternion", 4, func(v []float64) ([]float64, error) {
				var q Quaternion
				copy(q[:], v)
				a, err := fromQuaternion(q)
				return a[:], err
			}},
			op{"to_quaternion", 0, func(v []float64) ([]float64, error) {
				var a Angles
				copy(a[:], v)
				q, err := toQuaternion(a)
				return q[:], err
			}})
	}
	return ops
}

var ops = offered()

func opNames() string {
	names := make([]string, len(ops))
	for i, o := range ops {
		names[i] = o.name
	}
	return strings.Join(names, ",")
}

func putNumber(out *strings.Builder, x float64) {
	switch {
	case math.IsNaN(x):
		out.WriteString("NaN")
	case math.IsInf(x, 1):
		out.WriteString("Infinity")
	case math.IsInf(x, -1):
		out.WriteString("-Infinity")
	default:
		out.WriteString(strconv.FormatFloat(x, 'g', -1, 64)) // the shortest text that reads back as x
	}
}

func parseNumber(tok string) (float64, bool) {
	x, err := strconv.ParseFloat(tok, 64) // reads NaN, Infinity, -Infinity too
	return x, err == nil
}

func putRefusal(out *strings.Builder, message string) {
	if message == "" {
		message = "refused"
	}
	out.WriteByte('!')
	out.WriteString(strings.Join(strings.Fields(message), "_"))
}

// answer is the response to one request line ("error ..." for a malformed request).
func answer(line string) string {
	toks := strings.Fields(line)
	var kind *op
	for i := range ops {
		if len(toks) >= 3 && toks[0] == ops[i].name {
			kind = &ops[i]
		}
	}
	if kind == nil {
		return "error expected '" + strings.ReplaceAll(opNames(), ",", "|") + " <seq> <n> values...'"
	}
	seq := toks[1]
	width := kind.perRow
	if width == 0 {
		width = len(seq)
	}
	n, err := strconv.Atoi(toks[2])
	if err != nil || n < 0 || len(toks) != 3+n*width {
		return fmt.Sprintf("error expected <n> and then n rows of %d numbers", width)
	}
	var out strings.Builder
	out.Grow(24 * len(toks))
	out.WriteString("ok " + strconv.Itoa(n))
	for row := 0; row < n; row++ {
		out.WriteByte(' ')
		values := make([]float64, width)
		parsed := true
		for k := range values {
			var ok bool
			values[k], ok = parseNumber(toks[3+row*width+k])
			parsed = parsed && ok
		}
		if !parsed {
			putRefusal(&out, "unreadable number")
			continue
		}
		if seq != seqImplemented {
			putRefusal(&out, "this program implements "+seqImplemented+", not "+seq)
			continue
		}
		result, err := kind.fn(values)
		if err != nil {
			putRefusal(&out, err.Error())
			continue
		}
		for k, x := range result {
			if k > 0 {
				out.WriteByte(' ')
			}
			putNumber(&out, x)
		}
	}
	return out.String()
}

func main() {
	in := bufio.NewReaderSize(os.Stdin, 1<<20)
	out := bufio.NewWriterSize(os.Stdout, 1<<20)
	layout := ""
	if quaternionLayout != "" {
		layout = " quaternion_layout=" + quaternionLayout
	}
	fmt.Fprintf(out, "hello eulerlab-protocol 2 name=eulerlab-go-template version=0.2.0 conventions=%s "+
		"ops=%s%s degrees=0 batch=0\n", seqImplemented, opNames(), layout)
	out.Flush()
	for {
		line, err := in.ReadString('\n')
		if strings.TrimSpace(line) != "" {
			out.WriteString(answer(line))
			out.WriteByte('\n')
			out.Flush() // eulerlab waits for each line
		}
		if err == io.EOF {
			return
		}
		if err != nil {
			fmt.Fprintln(os.Stderr, "eulerlab adapter: reading stdin:", err)
			os.Exit(1)
		}
	}
}
